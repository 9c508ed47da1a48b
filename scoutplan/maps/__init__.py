"""The map layer: grids and the one path-scoring function (:mod:`.grid`), map files
(:mod:`.io`), size limits for untrusted files (:mod:`.limits`), and the authors' maps'
download cache (:mod:`.data`). Everything above it (followers, the episode, scenes)
reads maps through :class:`~scoutplan.maps.grid.GridMap`."""
