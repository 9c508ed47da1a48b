"""The scout: motion, camera, the sampled IPP tree and its gain strategies."""
