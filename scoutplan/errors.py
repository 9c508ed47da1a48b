"""Typed errors of scoutplan. All are ``ValueError`` subclasses so that callers that
only know the standard library still catch bad input."""

from __future__ import annotations


class ScoutplanError(ValueError):
    """Base class of every error scoutplan raises on bad input or misuse."""


class MapError(ScoutplanError):
    """A map is malformed: wrong shape, bad cost, unreadable or corrupt file."""


class PlanningError(ScoutplanError):
    """A planning request is invalid: start/goal outside the map or blocked, bad option."""


class CostBoundError(PlanningError):
    """The scout revealed a cell cheaper than the given ``c_min``: the lower bound that
    the optimality and infeasibility proofs rest on does not hold on this map."""


class FollowerOutputError(PlanningError):
    """A follower returned a path that is not a path of the request: wrong shape, NaN,
    not from the start cell to the goal cell, off the map, through a cell it may not
    cross, or of no finite cost. No bound or verdict may rest on it."""


class UnknownNameError(ScoutplanError, KeyError):
    """A follower, method or scene kind was asked for by a name nobody registered."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SceneError(ScoutplanError):
    """A scene spec is malformed or names data that cannot be found."""


class ConfigError(ScoutplanError):
    """A sweep config, a sweep's result folder or its options are not usable: unknown or
    bad key, a folder holding a different sweep, a sweep already running on it, no Dask."""


class ResultFileError(ScoutplanError):
    """A result file or folder is missing, unreadable, or not scoutplan's."""


class OutputError(ScoutplanError):
    """An output file cannot be written (a folder in its place, no permission, disk full)."""
