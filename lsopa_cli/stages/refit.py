"""Stage 5, refit (the paper's step 4): GPDM on [Y1; Y'; Y2] as one sequence from [X1; X'; X2].

A pose method's transition has no latents: there is nothing to refit, and the refit says so
(skipped); export then uses the transition's poses as they are.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..stage_data import Model, PoseTransition, Refit, SkippedModel, Transition, gpdm_options, run_fit


def refit(model: Model | SkippedModel, transition: Transition, config: dict, progress=None) -> Refit:
    if isinstance(transition, PoseTransition):
        return Refit.skip(f"method {transition.method} makes poses, not latents")
    if model.skipped:
        raise InputError(f"the transition has latents but the fit was skipped ({model.reason}): "
                         "run fit and solve again with one config")
    from ..models.sparse import inducing_count   # scipy.linalg: loaded only when a refit runs
    n_a = int(model.starts[1])
    Y, X = model.Y, model.X
    Y_new = np.concatenate([Y[:n_a], transition.features, Y[n_a:]])
    X_new = np.concatenate([X[:n_a], transition.latents, X[n_a:]])
    options = gpdm_options(config, Y.shape[1], X.shape[1])
    # The refit uses the fit's approximation: sparse on as many inducing latents if the fit was.
    options["inducing"] = None if model.inducing is None else inducing_count("sparse", model.inducing, len(Y_new))
    # The fitted hyperparameters the refit starts from belong to the model's kernels.
    for key, name in model.kernels().items():
        if options[key] != name:
            raise InputError(f"config key 'fit.{key}' is {options[key]}, but the model was fitted with "
                             f"{name}: run fit again with this config")
    # Start from the fitted hyperparameters: the new model extends the old one.
    refit_model = run_fit(Y_new, X_new, [0], model.alpha, model.beta, model.w, options,
                          int(config["refit"]["max_iter"]), progress)
    return Refit(refit_model, n_a=n_a, n_transition=int(len(transition.latents)))
