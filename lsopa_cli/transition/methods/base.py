"""The two kinds of transition method.

* A LatentMethod makes the transition in the GPDM's latent space: ``solve(X, n_a, f, config)``
  returns the transition group (latents [N', q], constraint residuals, status, ...); the stage
  chain decodes it with the GPDM's prediction (GPDM.predict), refits and exports it.
* A PoseMethod needs no model: ``fill(gap)`` returns the local rotations [K, J, 3, 3] and root
  positions [K, 3] of the K frames strictly between A's last and B's first frame of a Gap. The
  refit is skipped for it. ``own_frames(seconds)`` says whether a gap that long is made of the
  clips' own frames (a motion graph, which picks its own joins), so that --search keeps the
  clips' ends for it.
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Callable


@dataclass(frozen=True)
class LatentMethod:
    name: str
    summary: str
    solve: Callable
    uses_model: bool = True


def _never(seconds: float) -> bool:
    return False


@dataclass(frozen=True)
class PoseMethod:
    name: str
    summary: str
    fill: Callable
    uses_model: bool = False
    own_frames: Callable[[float], bool] = _never
