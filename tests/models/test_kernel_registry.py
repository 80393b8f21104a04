"""Every registered kernel: gradients against central differences, cross/diag/K agreeing, and
the two default kernels against their formulas written out. Generic over kernels.KERNELS, so a
newly registered kernel is tested without a new test."""

import numpy as np
import pytest

from lsopa_cli.models.kernels import DEFAULT_DYNAMICS, DEFAULT_OBSERVATION, KERNELS, Kernel, get_kernel
from finite_differences import central_fd

NAMES = sorted(KERNELS)


def setup(name, seed=0, n=7, q=3):
    rng = np.random.default_rng(seed)
    kern = get_kernel(name)
    X = rng.standard_normal((n, q))
    params = rng.uniform(0.5, 2.0, kern.n_params)
    G = rng.standard_normal((n, n))
    return kern, X, params, G + G.T          # param_grad and x_grad take a symmetric G


def test_registry_names_and_parameter_counts():
    assert DEFAULT_OBSERVATION in KERNELS and DEFAULT_DYNAMICS in KERNELS
    for name, cls in KERNELS.items():
        assert issubclass(cls, Kernel) and cls.name == name
        assert cls.n_params == len(cls.param_names) >= 1
    with pytest.raises(ValueError, match="unknown kernel"):
        get_kernel("no_such_kernel")


@pytest.mark.parametrize("name", NAMES)
def test_param_grad_vs_central_differences(name):
    kern, X, p, G = setup(name)
    g = kern.param_grad(G, kern.K(X, p)[1], p)
    fd = central_fd(lambda v: float(np.sum(G * kern.K(X, v)[0])), p)
    assert g.shape == (kern.n_params,)
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7 * np.abs(fd).max())


@pytest.mark.parametrize("name", NAMES)
def test_x_grad_vs_central_differences(name):
    kern, X, p, G = setup(name, seed=1)
    g = kern.x_grad(G, kern.K(X, p)[1], p, X)
    fd = central_fd(lambda v: float(np.sum(G * kern.K(v, p)[0])), X)
    assert g.shape == X.shape
    np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-7 * np.abs(fd).max())


@pytest.mark.parametrize("name", NAMES)
def test_gradients_do_not_depend_on_call_order_or_buffers(name):
    kern, X, p, G = setup(name, seed=2)
    K, cache = kern.K(X, p)
    ref = (K.copy(), kern.param_grad(G, cache, p), kern.x_grad(G, cache, p, X))
    buf = kern.buffers(len(X))
    for _ in range(2):   # the second pass reuses buffers the first one filled
        K, cache = kern.K(X, p, out=buf)
        gx = kern.x_grad(G, cache, p, X)      # x first this time
        gp = kern.param_grad(G, cache, p)
        for u, v in zip(ref, (K, gp, gx)):
            np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize("name", NAMES)
def test_cross_diag_and_K_agree(name):
    kern, X, p, _ = setup(name, seed=3)
    C = kern.cross(X, X, p)
    np.testing.assert_allclose(kern.diag(X, p), np.diagonal(C), rtol=1e-12, atol=1e-12)
    # K is the noise-free kernel plus the noise variance on the diagonal only
    np.testing.assert_allclose(kern.K(X, p)[0], C + kern.noise_variance(p) * np.eye(len(X)),
                               rtol=1e-12, atol=1e-12)
    Xnew = X[:4] + 0.3
    assert kern.cross(X, Xnew, p).shape == (len(X), 4) and kern.diag(Xnew, p).shape == (4,)


@pytest.mark.parametrize("name", NAMES)
def test_prediction_gradients_vs_central_differences(name):
    kern, X, p, _ = setup(name, seed=4)
    x = np.array([0.2, -0.4, 0.7])
    fd = np.column_stack([central_fd(lambda v: kern.cross(X, v[None, :], p)[i, 0], x) for i in range(len(X))]).T
    np.testing.assert_allclose(kern.cross_grad_x(X, x, p), fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(kern.diag_grad_x(x, p), central_fd(lambda v: kern.diag(v[None, :], p)[0], x),
                               rtol=1e-6, atol=1e-8)


def naive(name, X, Z, p):
    """The two default kernels' noise-free formulas (docs/method.md section 2), loop by loop."""
    out = np.empty((len(X), len(Z)))
    for i, x in enumerate(X):
        for j, z in enumerate(Z):
            r2 = np.sum((x - z) ** 2)
            out[i, j] = (np.exp(-p[0] / 2 * r2) if name == "rbf"
                         else p[0] * np.exp(-p[1] / 2 * r2) + p[2] * x @ z)
    return out


@pytest.mark.parametrize("name, noise_index", [("rbf", 1), ("rbf_linear", 3)])
def test_default_kernels_match_their_formulas(name, noise_index):
    kern, X, p, _ = setup(name, seed=5)
    Z = X[:3] - 0.5
    np.testing.assert_allclose(kern.cross(X, Z, p), naive(name, X, Z, p), rtol=1e-12)
    K = naive(name, X, X, p) + np.eye(len(X)) / p[noise_index]
    np.testing.assert_allclose(kern.K(X, p)[0], K, rtol=1e-12)
