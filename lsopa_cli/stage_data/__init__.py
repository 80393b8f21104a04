"""What the stages pass each other: one class per group of the artifacts, each with
``to_group()`` (the group exactly as written) and ``from_group(group)`` (checked against the
layout, a damaged group an InputError). Stages take and return these and import them from here,
never from each other; only code that reads or writes artifacts sees the groups.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .clip import Clip, slice_motion
from .init_data import InitData
from .model import DEFAULT_KERNELS, Model, SkippedModel, gpdm_options, run_fit
from .refit import Refit
from .transition import LatentTransition, PoseTransition, Transition

if TYPE_CHECKING:
    from ..artifacts import Artifact

# The class of each group an artifact may hold.
GROUP_TYPES = {"clip": Clip, "clip_a": Clip, "clip_b": Clip, "init": InitData, "model": Model,
               "transition": Transition, "refit": Refit}


def from_artifact(art: Artifact, *names: str) -> tuple:
    """The named groups of a read artifact as stage data, in the order named."""
    return tuple(GROUP_TYPES[name].from_group(art[name], art.path, name) for name in names)


__all__ = ["Clip", "InitData", "Model", "SkippedModel", "Transition", "LatentTransition", "PoseTransition", "Refit",
           "DEFAULT_KERNELS", "GROUP_TYPES", "from_artifact", "gpdm_options", "run_fit", "slice_motion"]
