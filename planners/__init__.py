"""Follower planner implementations, registered by name in scoutplan's registry."""
