"""Stage 3, fit: GPDM MAP on the two context windows (two sequences, docs/method.md section 2).

fit.approximation may choose the sparse objective (models.sparse) for long contexts; the model
records its inducing count then.

A method that does not use the model (a pose method: it fills the gap from the clips alone) gets
no fit: the model says it was skipped and why, as a pose method's refit does.
"""

from __future__ import annotations

import numpy as np

from ..stage_data import InitData, Model, SkippedModel, gpdm_options, run_fit
from ..transition import methods


def model_used(method: str) -> bool:
    """Whether transition method `method` reads the fitted GPDM (its registry entry says so)."""
    return methods.get(method).uses_model


def fit(init: InitData, config: dict, progress=None) -> Model | SkippedModel:
    """`config` is the fit's view (stage_table): {"fit": ...}, or {"solve": {"method": m}} for a
    method that uses no model."""
    if "fit" not in config:
        method = config["solve"]["method"]
        return SkippedModel(f"method {method} makes poses from the clips, not from the model")
    from ..models.sparse import inducing_count   # scipy.linalg: loaded only when a fit runs
    Y, X0 = init.Y, init.X0
    cfg = config["fit"]
    options = gpdm_options(config, Y.shape[1], X0.shape[1])
    options["inducing"] = inducing_count(cfg["approximation"], cfg["inducing"], len(Y))
    return run_fit(Y, X0, init.starts, cfg["alpha"], cfg["beta"], np.full(Y.shape[1], float(cfg["w"])),
                   options, int(cfg["max_iter"]), progress)
