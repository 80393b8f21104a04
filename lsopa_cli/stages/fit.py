"""Stage 3, fit: GPDM MAP on the two context windows (two sequences, docs/method.md section 2)."""

from __future__ import annotations

import numpy as np

from ..stage_data import InitData, Model, gpdm_options, run_fit


def fit(init: InitData, config: dict, progress=None) -> Model:
    Y, X0 = init.Y, init.X0
    cfg = config["fit"]
    options = gpdm_options(config, Y.shape[1], X0.shape[1])
    return run_fit(Y, X0, init.starts, cfg["alpha"], cfg["beta"], np.full(Y.shape[1], float(cfg["w"])),
                   options, int(cfg["max_iter"]), progress)
