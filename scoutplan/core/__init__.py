"""The episode core: the loop of the paper's Alg. 1 (:mod:`.episode`), what the scout
knows of the map (:mod:`.knowledge`), the follower side with its bounds and verdicts
(:mod:`.verdict`), and the compact forms of an episode's history (:mod:`.compact`)."""
