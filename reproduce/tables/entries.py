"""The records every table shares: a quantity, and a joint's value, the paper's beside statadj's."""

from __future__ import annotations

from typing import NamedTuple


class Entry(NamedTuple):
    """One quantity: the paper's printed value (None where it prints none) and statadj's."""

    label: str
    paper: float | None
    statadj: float

    @property
    def difference(self) -> float | None:
        """statadj − paper, or None without a printed value."""
        return None if self.paper is None else self.statadj - self.paper


class JointEntry(NamedTuple):
    """Joint ``joint``'s value at ``key`` (a time in s, or a situation's number), paper and ours."""

    key: float
    joint: int
    paper: float
    statadj: float

    @property
    def difference(self) -> float:
        """statadj − paper."""
        return self.statadj - self.paper
