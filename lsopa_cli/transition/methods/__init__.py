"""Every transition method, in one registry.

The CLI (`blend --method`, `solve --method`), the config (`solve.method`), `evaluate --methods`
and `plot` all read their choices from REGISTRY. Adding a method is one module in this package
(a LatentMethod or a PoseMethod, see base.py) and one entry in the tuple below.
"""

from __future__ import annotations

from . import continuation, dead_blending, hermite, inertialization, latent, slerp
from .base import LatentMethod, PoseMethod

REGISTRY: dict = {m.name: m for m in (
    latent.LSOPA,
    latent.LINEAR,
    latent.RANDOM,
    slerp.METHOD,
    hermite.METHOD,
    continuation.METHOD,
    inertialization.METHOD,
    dead_blending.METHOD,
)}

NAMES = tuple(REGISTRY)


def get(name: str) -> PoseMethod | LatentMethod:
    """The method registered under `name` (KeyError names the known ones)."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown transition method {name!r} (known: {', '.join(NAMES)})") from None


__all__ = ["REGISTRY", "NAMES", "get", "LatentMethod", "PoseMethod"]
