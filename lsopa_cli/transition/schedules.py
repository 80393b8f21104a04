"""The LSOPA presets: the bow schedule l(i), the cone schedule theta(i) and the bow direction C.

For frames i = 1..N' of the transition (docs/method.md section 3):

* l(i) >= 0 sets how far frame i bows out from the straight line a -> b, in units of one step
  |d|/(N'+1) (constraint (20): |B'_i| = l(i) |d| / (N'+1)).
* theta(i) > 0 is the half-angle of the cone around C in which the bow may point
  (constraint (21)). theta >= 180 deg leaves the direction free.
* C is a direction in omega, the hyperplane through a perpendicular to d = b - a.

A schedule is either an explicit list of N' numbers or a named dict:

    {"schedule": "constant", "value": v}     l(i) = v
    {"schedule": "sine", "peak": p}          l(i) = p sin(pi i / (N'+1))   (zero at both ends,
                                                                        p in the middle)

theta schedules take the same forms plus an optional ``"unit": "deg" | "rad"`` key (a list
uses the ``unit`` argument). theta values are returned in radians.

All errors are ``ValueError`` with a message naming the schedule and the problem, so a caller
can wrap them into a config error without rewording.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

SCHEDULES = {"constant": {"value"}, "sine": {"peak"}}   # schedule name -> its keys


def _check_n(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"the number of transition frames N' must be an integer >= 1, got {n!r}")
    return int(n)


def _expand(spec, n: int, what: str, extra_keys: set[str] = frozenset()) -> np.ndarray:
    """Turn a list or named-schedule dict into an array [n] (no range checks yet)."""
    if isinstance(spec, Mapping):
        name = spec.get("schedule")
        if name not in SCHEDULES:
            raise ValueError(f"{what}: unknown schedule name {name!r} "
                             f"(known: {', '.join(sorted(SCHEDULES))})")
        need = SCHEDULES[name]
        missing = need - set(spec)
        if missing:
            raise ValueError(f"{what}: schedule {name!r} needs key(s) {', '.join(sorted(missing))}")
        unknown = set(spec) - need - {"schedule"} - set(extra_keys)
        if unknown:
            raise ValueError(f"{what}: schedule {name!r} has unknown key(s) "
                             f"{', '.join(sorted(map(str, unknown)))}")
        key = next(iter(need))
        value = _number(spec[key], f"{what}.{key}")
        if name == "constant":
            return np.full(n, value)
        i = np.arange(1, n + 1)
        return value * np.sin(np.pi * i / (n + 1))
    if isinstance(spec, (str, bytes)) or not isinstance(spec, (Sequence, np.ndarray)):
        raise ValueError(f"{what}: expected a list of {n} numbers or a schedule dict, got {spec!r}")
    if len(spec) != n:
        raise ValueError(f"{what}: the list has {len(spec)} values but N' = {n}")
    return np.array([_number(v, f"{what}[{k}]") for k, v in enumerate(spec)], dtype=float)


def _number(v, what: str) -> float:
    if isinstance(v, bool):
        raise ValueError(f"{what}: expected a number, got {v!r}")
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a number, got {v!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"{what}: must be finite, got {v!r}")
    return x


def expand_l(spec: Mapping | Sequence[float], n: int) -> np.ndarray:
    """The bow schedule l(i), i = 1..n, as an array [n]; every l(i) >= 0."""
    n = _check_n(n)
    values = _expand(spec, n, "l")
    bad = np.flatnonzero(values < 0)
    if bad.size:
        raise ValueError(f"l: must be >= 0, but l({bad[0] + 1}) = {values[bad[0]]:g}")
    return values


def expand_theta(spec: Mapping | Sequence[float], n: int, unit: str = "deg") -> np.ndarray:
    """The cone schedule theta(i), i = 1..n, in radians, as an array [n]; every theta(i) > 0.

    ``unit`` ("deg" or "rad") is how the numbers in ``spec`` are written; a dict may override it
    with its own ``"unit"`` key. Values >= 180 deg are kept: they mean "any direction".
    """
    n = _check_n(n)
    if isinstance(spec, Mapping) and "unit" in spec:
        unit = spec["unit"]
    if unit not in ("deg", "rad"):
        raise ValueError(f"theta: unit must be 'deg' or 'rad', got {unit!r}")
    values = _expand(spec, n, "theta", extra_keys={"unit"})
    bad = np.flatnonzero(values <= 0)
    if bad.size:
        raise ValueError(f"theta: must be > 0, but theta({bad[0] + 1}) = {values[bad[0]]:g} {unit}")
    return np.deg2rad(values) if unit == "deg" else values


def resolve_direction(C: str | ArrayLike | None, a: ArrayLike, b: ArrayLike, a_prev: ArrayLike | None = None,
                      b_next: ArrayLike | None = None, rtol: float = 1e-9) -> np.ndarray:
    """The unit bow direction c [q] in omega, from a given vector or from "auto".

    a [q] is A's last latent, b [q] B's first, d = b - a, P = I - d d^T / |d|^2.

    * C a vector [q]: c = P C / |P C|. If |P C| <= rtol |C|, C is (numerically) parallel to d
      and nothing of it lies in omega: ValueError("C is parallel to b - a ...").
    * C = "auto": c = P (v_A - v_B) / |...| with v_A = a - a_prev (A's exit velocity) and
      v_B = b_next - b (B's entry velocity); a missing neighbour drops its term. Why: a cubic
      Hermite curve from a to b with end tangents v_A, v_B deviates from the chord by
      t (1-t) [(1-t) v_A - t v_B] (times N'+1), i.e. by (v_A - v_B)/8 at the midpoint; so this
      is the side a velocity-matched curve bows toward, keeping A's exit momentum.
      If that projection is ~0 (<= rtol max(|v|, |d|), or no neighbours given) the fallback is
      deterministic: the coordinate axis e_k most perpendicular to d (lowest k on ties),
      projected onto omega.

    Needs |d| > 0 and q >= 2 (omega is a point for q = 1); otherwise ValueError. The solver only
    calls this when a bow is actually needed, so those degenerate cases never reach it there.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = b - a
    q = a.size
    dn = np.linalg.norm(d)
    if dn == 0.0:
        raise ValueError("C: a and b coincide, so omega (the plane perpendicular to b - a) "
                         "is undefined")
    if q < 2:
        raise ValueError("C: the latent space is 1-D (q = 1), so omega is a point and there is "
                         "no bow direction")
    e = d / dn

    def project(v):
        return v - (v @ e) * e

    if isinstance(C, str):
        if C != "auto":
            raise ValueError(f"C: expected a vector of length {q} or 'auto', got {C!r}")
        v = np.zeros(q)
        if a_prev is not None:
            v += a - np.asarray(a_prev, dtype=float)
        if b_next is not None:
            v -= np.asarray(b_next, dtype=float) - b
        pv = project(v)
        if np.linalg.norm(pv) > rtol * max(np.linalg.norm(v), dn):
            return pv / np.linalg.norm(pv)
        k = int(np.argmin(np.abs(e)))
        pv = project(np.eye(q)[k])
        return pv / np.linalg.norm(pv)

    C = np.asarray(C, dtype=float)
    if C.shape != (q,):
        raise ValueError(f"C: expected a vector of length {q} (the latent dimension), "
                         f"got shape {C.shape}")
    if not np.all(np.isfinite(C)):
        raise ValueError("C: must be finite")
    pc = project(C)
    if np.linalg.norm(pc) <= rtol * np.linalg.norm(C) or not np.any(C):
        raise ValueError("C is parallel to b - a (or zero): nothing of it lies in the plane omega")
    return pc / np.linalg.norm(pc)
