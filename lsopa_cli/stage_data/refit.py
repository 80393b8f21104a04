"""The refit group (lsopa.refit): the GPDM refitted on [Y1; Y'; Y2] as one sequence, or, for a
pose method's transition (no latents to refit), the record that the refit was skipped."""

from __future__ import annotations

from dataclasses import dataclass

from .common import present
from .model import Model


@dataclass
class Refit:
    model: Model | None              # None: skipped
    n_a: int | None = None           # A's frames in the refitted sequence (the transition's start)
    n_transition: int | None = None  # N', the transition's frames in it
    reason: str | None = None        # why it was skipped

    @classmethod
    def skip(cls, reason: str) -> Refit:
        return cls(None, reason=reason)

    @property
    def skipped(self) -> bool:
        return self.model is None

    def to_group(self) -> dict:
        if self.skipped:
            return present({"skipped": 1, "reason": self.reason})
        return {**self.model.to_group(), "n_a": self.n_a, "n_transition": self.n_transition, "skipped": 0}

    @classmethod
    def from_group(cls, group: dict, path: str | None = None, name: str = "refit") -> Refit:
        if group.get("skipped", 0):
            # Nothing of a skipped refit is read (export uses the transition's poses).
            return cls.skip(group.get("reason"))
        return cls(Model.from_group(group, path, name), group["n_a"], group["n_transition"])
