"""Validation of config dataclass fields."""

from __future__ import annotations

from collections.abc import Mapping


def check_fields(owner: str, checks: Mapping[str, bool]) -> None:
    """Raise ValueError naming every field of ``owner`` whose check is False."""
    bad = [name for name, ok in checks.items() if not ok]
    if bad:
        raise ValueError(f"{owner}: invalid field(s) {', '.join(bad)}")
