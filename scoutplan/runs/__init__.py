"""Running many episodes and keeping their records: sweeps (:mod:`.sweep`), resuming
them (:mod:`.resume`), time-bounded worker processes (:mod:`.workers`), run records and
result folders (:mod:`.results_io`, :mod:`.provenance`) and tables (:mod:`.export`)."""
