"""What the stage-data tests share: the samples, a config whose fits take a few iterations, and
a group comparison down to dtypes. (Its own name, not conftest: a test module imports it.)"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lsopa_cli.config import load_config

SAMPLES = Path(__file__).resolve().parents[2] / "data_samples"


def small_config(method: str = "lsopa") -> dict:
    config = load_config(None)
    config["init"].update(context_a=20, context_b=20)
    config["fit"]["max_iter"] = 15
    config["refit"]["max_iter"] = 15
    config["solve"].update(frames=5, method=method)
    return config


def assert_same_group(mine: dict, theirs: dict, where: str = "", rtol: float = 0.0) -> None:
    """Same keys; arrays of the same dtype, shape and values (to rtol, when given); attributes of
    the same type and value (to rtol, the numbers)."""
    assert set(mine) == set(theirs), (where, set(mine) ^ set(theirs))
    for key in mine:
        a, b = mine[key], theirs[key]
        name = f"{where}/{key}"
        if isinstance(b, dict):
            assert isinstance(a, dict), name
            assert_same_group(a, b, name, rtol)
        elif isinstance(b, np.ndarray):
            assert isinstance(a, np.ndarray), name
            assert (a.dtype, a.shape) == (b.dtype, b.shape), name
            if rtol and a.dtype.kind == "f":
                np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol, err_msg=name)
            else:
                np.testing.assert_array_equal(a, b, err_msg=name)
        elif rtol and isinstance(b, float):
            assert type(a) is float and abs(a - b) <= rtol * max(1.0, abs(b)), (name, a, b)
        else:
            assert type(a) is type(b) and a == b, (name, a, b)
