"""Stage 3, fit: GPDM MAP on the two context windows (two sequences, docs/method.md section 2)."""

from __future__ import annotations

import numpy as np

from ..stage_data import gpdm_options, run_fit


def fit(init_art, config: dict, progress=None) -> dict:
    init = init_art["init"]
    Y, X0 = init["Y"], init["X0"]
    cfg = config["fit"]
    options = gpdm_options(config, Y.shape[1], X0.shape[1])
    model = run_fit(Y, X0, init["starts"], cfg["alpha"], cfg["beta"], np.full(Y.shape[1], float(cfg["w"])),
                    options, int(cfg["max_iter"]), progress)
    return {**init_art.groups, "model": model}
