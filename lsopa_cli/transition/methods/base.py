"""The two kinds of transition method.

* A LatentMethod makes the transition in the GPDM's latent space: ``solve(X, n_a, f, config)``
  returns the transition group (latents [N', q], constraint residuals, status, ...); the stage
  chain decodes it with the GPDM's prediction (GPDM.predict), refits and exports it.
* A PoseMethod needs no model: ``fill(gap)`` returns the local rotations [K, J, 3, 3] and root
  positions [K, 3] of the K frames strictly between A's last and B's first frame of a Gap. The
  refit is skipped for it.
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


@dataclass(frozen=True)
class PoseMethod:
    name: str
    summary: str
    fill: Callable
    uses_model: bool = False
