"""Stage 5, refit (the paper's step 4): GPDM on [Y1; Y'; Y2] as one sequence from [X1; X'; X2].

A pose method's transition has no latents: there is nothing to refit, and the refit group says
so (skipped = 1); export then uses the transition's poses as they are.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..stage_data import gpdm_options, model_kernels, run_fit


def refit(transition_art, config: dict, progress=None) -> dict:
    model, trans = transition_art["model"], transition_art["transition"]
    if trans["kind"] == "poses":
        return {**transition_art.groups,
                "refit": {"skipped": 1, "reason": f"method {trans['method']} makes poses, not latents"}}
    n_a = int(model["starts"][1])
    Y, X = model["Y"], model["X"]
    Y_new = np.concatenate([Y[:n_a], trans["features"], Y[n_a:]])
    X_new = np.concatenate([X[:n_a], trans["latents"], X[n_a:]])
    options = gpdm_options(config, Y.shape[1], X.shape[1])
    # The fitted hyperparameters the refit starts from belong to the model's kernels.
    for key, name in model_kernels(model).items():
        if options[key] != name:
            raise InputError(f"config key 'fit.{key}' is {options[key]}, but the model was fitted with "
                             f"{name}: run fit again with this config")
    # Start from the fitted hyperparameters: the new model extends the old one.
    refit_model = run_fit(Y_new, X_new, [0], model["alpha"], model["beta"], model["w"], options,
                          int(config["refit"]["max_iter"]), progress)
    refit_model["n_a"] = n_a
    refit_model["n_transition"] = int(len(trans["latents"]))
    refit_model["skipped"] = 0
    return {**transition_art.groups, "refit": refit_model}
