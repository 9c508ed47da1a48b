"""The scout: motion, camera, the sampled IPP tree, its gain strategies and the choice
of the next flight segment (:class:`~scoutplan.scout.planner.SegmentPlanner`)."""
