"""Every transition method, in one registry.

The CLI (`blend --method`, `solve --method`), the config (`solve.method`), `evaluate --methods`
and `plot` all read their choices from here. Adding a method is one module in this package (a
LatentMethod or a PoseMethod, see base.py) and one row in TABLE below.

The table names each method's module and whether it uses the fitted model, so that checking a
config or listing the choices imports no method (a method's module loads scipy, the GP and the
finishing); ``get`` imports a method's module when the method is first asked for.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import import_module

from .base import LatentMethod, PoseMethod

# name: (module in this package, attribute, uses the fitted GPDM)
TABLE: dict[str, tuple[str, str, bool]] = {
    "lsopa": ("latent", "LSOPA", True),
    "linear": ("latent", "LINEAR", True),
    "random": ("latent", "RANDOM", True),
    "slerp": ("slerp", "METHOD", False),
    "hermite": ("hermite", "METHOD", False),
    "continuation": ("continuation", "METHOD", False),
    "inertialization": ("inertialization", "METHOD", False),
    "dead_blending": ("dead_blending", "METHOD", False),
}

NAMES = tuple(TABLE)


def _known(name: str) -> tuple[str, str, bool]:
    try:
        return TABLE[name]
    except KeyError:
        raise KeyError(f"unknown transition method {name!r} (known: {', '.join(NAMES)})") from None


def get(name: str) -> PoseMethod | LatentMethod:
    """The method registered under `name` (KeyError names the known ones)."""
    module, attribute, _ = _known(name)
    return getattr(import_module(f".{module}", __name__), attribute)


def uses_model(name: str) -> bool:
    """Whether method `name` solves in the fitted model's latent space (without importing it)."""
    return _known(name)[2]


class _Registry(Mapping):
    """name -> method, each imported when first looked up."""

    def __getitem__(self, name):
        if name not in TABLE:
            raise KeyError(name)
        return get(name)

    def __iter__(self):
        return iter(NAMES)

    def __len__(self):
        return len(NAMES)


REGISTRY: Mapping = _Registry()

__all__ = ["REGISTRY", "NAMES", "TABLE", "get", "uses_model", "LatentMethod", "PoseMethod"]
