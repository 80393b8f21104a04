"""The fit section's kernel keys: names checked against the registry, alpha / beta lengths
against the chosen kernels, and a refit that would mix kernels refused, all as clean errors."""

import numpy as np
import pytest

from lsopa_cli.config import DEFAULTS, load_config
from lsopa_cli.errors import InputError
from lsopa_cli.stage_data import LatentTransition, Model
from lsopa_cli.stages.refit import refit


def _load(tmp_path, text):
    p = tmp_path / "c.yaml"
    p.write_text(text)
    return load_config(p)


def test_defaults_are_the_original_kernels():
    assert DEFAULTS["fit"]["dynamics_kernel"] == "rbf_linear"
    assert DEFAULTS["fit"]["observation_kernel"] == "rbf"


@pytest.mark.parametrize("text, words", [
    ("fit:\n  dynamics_kernel: matern\n", ["fit.dynamics_kernel", "rbf, rbf_linear", "matern"]),
    ("fit:\n  observation_kernel: [rbf]\n", ["fit.observation_kernel", "rbf, rbf_linear"]),
    ("fit:\n  alpha: [1, 2, 3]\n", ["fit.alpha", "4 values", "rbf_linear", "got 3"]),
    ("fit:\n  beta: [1, 2, 3, 4]\n", ["fit.beta", "2 values", "got 4"]),
    # another kernel with parameters given for the default one
    ("fit:\n  dynamics_kernel: rbf\n  alpha: [0.9, 1.0, 0.1, 2.7]\n",
     ["fit.alpha", "2 values", "fit.dynamics_kernel rbf", "got 4"]),
    ("fit:\n  observation_kernel: rbf_linear\n  beta: [1.0, 2.7]\n", ["fit.beta", "4 values", "got 2"]),
])
def test_bad_kernel_config_is_a_clean_error(tmp_path, text, words):
    with pytest.raises(InputError) as err:
        _load(tmp_path, text)
    for word in words:
        assert word in str(err.value)
    assert "c.yaml" in str(err.value)


def test_another_kernel_with_its_own_presets_is_accepted(tmp_path):
    cfg = _load(tmp_path, "fit:\n  dynamics_kernel: rbf\n  alpha: [1.0, 2.0]\n"
                          "  observation_kernel: rbf_linear\n  beta: [1.0, 1.0, 0.1, 100.0]\n")
    assert cfg["fit"]["dynamics_kernel"] == "rbf" and cfg["fit"]["alpha"] == [1.0, 2.0]
    assert cfg["fit"]["beta"] == [1.0, 1.0, 0.1, 100.0]


def test_refit_refuses_a_config_whose_kernels_differ_from_the_model():
    rng = np.random.default_rng(0)
    model = {"X": rng.standard_normal((6, 2)), "Y": rng.standard_normal((6, 3)), "alpha": np.ones(2),
             "beta": np.ones(2), "w": np.ones(3), "mean": np.zeros(3), "starts": np.array([0, 3]),
             "dynamics_kernel": "rbf"}
    trans = LatentTransition(latents=rng.standard_normal((2, 2)), features=rng.standard_normal((2, 3)),
                             variance=np.zeros(2))
    config = {k: dict(v) for k, v in DEFAULTS.items()}
    with pytest.raises(InputError, match="fit.dynamics_kernel' is rbf_linear, but the model was fitted with rbf"):
        refit(Model(**model), trans, config)


def test_a_kernel_chosen_without_its_parameters_starts_from_its_own_presets(tmp_path):
    cfg = _load(tmp_path, "fit:\n  dynamics_kernel: rbf\n  observation_kernel: rbf_linear\n")
    assert cfg["fit"]["alpha"] == [1.0, np.e] and cfg["fit"]["beta"] == [0.9, 1.0, 0.1, np.e]
    given = _load(tmp_path, "fit:\n  dynamics_kernel: rbf\n  alpha: [2.0, 3.0]\n")
    assert given["fit"]["alpha"] == [2.0, 3.0] and given["fit"]["beta"] == DEFAULTS["fit"]["beta"]
    # The defaults are the default kernels' presets, the paper's alpha and beta.
    assert DEFAULTS["fit"]["alpha"] == [0.9, 1.0, 0.1, np.e] and DEFAULTS["fit"]["beta"] == [1.0, np.e]
