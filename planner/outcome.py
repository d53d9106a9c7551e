"""How an episode ends, one vocabulary for the grid's closed loop, SUMO's episodes, the
runs CSV and the reports (a ``StrEnum``: each member is its CSV string)."""

from __future__ import annotations

from enum import StrEnum


class Outcome(StrEnum):
    """The end of an episode."""

    #: The ego's centre reached the target-lane centre (within the merge tolerance).
    MERGE = "merge"
    #: The ego touched another body (a contact ends the episode at once).
    COLLISION = "collision"
    #: Unmerged within the timeout distance of the obstacle, stopped too long, or out of
    #: time (the grid's "failure" and its step limit alike).
    TIMEOUT = "timeout"


#: Outcomes that are failures (a sweep draws their pictures).
FAILURES = (Outcome.COLLISION, Outcome.TIMEOUT)
