"""Pictures drawn from saved results: episode and study figures (:mod:`.plotting`) and
episode animations (:mod:`.animation`). Algorithms never draw; these read records."""
