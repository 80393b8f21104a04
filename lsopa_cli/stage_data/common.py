"""What every stage-data class shares: a group leaves out what it does not hold."""

from __future__ import annotations


def present(entries: dict) -> dict:
    """`entries` without those that are None: an optional key is absent, never stored empty."""
    return {key: value for key, value in entries.items() if value is not None}
