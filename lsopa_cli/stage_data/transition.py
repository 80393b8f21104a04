"""The transition group (lsopa.transition and later): what solve made, by one of two kinds.

A latent method's transition is latents in the model's space, decoded to features with their
GP variance; a pose method's is frames at A's rate. The group's ``kind`` says which.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..artifact_layout import check_group
from .common import present


class Transition:
    """Either kind; ``Transition.from_group`` reads a group into the one its kind names."""

    kind: ClassVar[str]

    @classmethod
    def from_group(cls, group: dict, path: str | None = None, name: str = "transition") -> Transition:
        check_group(name, group, path)     # the kind is one of KINDS from here on
        return KINDS[group.get("kind", "latents")].read(group)


@dataclass
class LatentTransition(Transition):
    kind: ClassVar[str] = "latents"
    latents: np.ndarray                    # [N', q] x'_1..x'_N'
    features: np.ndarray                   # [N', D] their decoded (standardised) features
    variance: np.ndarray                   # [N'] their GP predictive variance
    # What the method reports (the layout does not require these: a group read from a file may
    # lack them, None then).
    method: str | None = None
    residuals: np.ndarray | None = None    # [N', 3] of constraints 19-21
    l: np.ndarray | None = None            # [N'] bow schedule
    theta: np.ndarray | None = None        # [N'] cone half-angles, radians
    status: str | None = None              # per frame, ";"-joined
    direction: np.ndarray | None = None    # [q] the bow direction C, when one was used

    FIELDS: ClassVar = ("latents", "features", "variance", "method", "residuals", "l", "theta", "status",
                        "direction")

    def to_group(self) -> dict:
        return present({"kind": self.kind, **{key: getattr(self, key) for key in self.FIELDS}})

    @classmethod
    def read(cls, group: dict) -> LatentTransition:
        """From a group already checked (from_group checks it)."""
        return cls(*(group[key] for key in cls.FIELDS[:3]), *(group.get(key) for key in cls.FIELDS[3:]))


@dataclass
class PoseTransition(Transition):
    kind: ClassVar[str] = "poses"
    rotations: np.ndarray                  # [K, J, 3, 3] local rotations of the K frames at A's rate
    root_positions: np.ndarray             # [K, 3]
    method: str | None = None
    # With solve.search (transition.search): A's last frame kept, B's first (at A's rate), the
    # matching cost there and at the clips' own ends (cm). None without a search.
    exit_frame: int | None = None
    entry_frame: int | None = None
    match_cost: float | None = None
    end_cost: float | None = None
    # How many better-matching cuts the search declined: their finished transitions were less
    # plausible than the one kept (transition.cut_choice).
    declined: int | None = None
    # With solve.frames auto (transition.length): the length (s) and its pose, speed and turn parts.
    length_s: float | None = None
    length_parts: np.ndarray | None = None

    FIELDS: ClassVar = ("method", "exit_frame", "entry_frame", "match_cost", "end_cost", "declined", "length_s",
                        "length_parts")

    def to_group(self) -> dict:
        return present({"kind": self.kind, "rotations": self.rotations, "root_positions": self.root_positions,
                        **{key: getattr(self, key) for key in self.FIELDS}})

    @classmethod
    def read(cls, group: dict) -> PoseTransition:
        """From a group already checked (from_group checks it)."""
        return cls(group["rotations"], group["root_positions"], *(group.get(key) for key in cls.FIELDS))


KINDS = {t.kind: t for t in (LatentTransition, PoseTransition)}
