"""GPDM maths: gradients vs finite differences, the objective vs a naive implementation, the fit
and the latent-to-pose map."""

import numpy as np
import pytest

from lsopa_cli.models import kernels
from lsopa_cli.models.gpdm import (
    GPDMMap,
    GPDMObjective,
    dynamics_indices,
    fit_gpdm,
    neg_log_posterior,
    neg_log_posterior_and_grad,
    neg_log_posterior_and_grad_log,
    pack_log_params,
    unpack_log_params,
)
from lsopa_cli.models.pca import PCA

N, D, Q = 20, 5, 3
N1 = 12  # length of sequence A in the two-sequence case


def problem(seed=0, n=N, d=D, q=Q):
    rng = np.random.default_rng(seed)
    X = rng.standard_normal((n, q))
    Y = rng.standard_normal((n, d))
    Y -= Y.mean(axis=0)
    alpha = np.array([0.9, 1.0, 0.1, np.e]) * rng.uniform(0.7, 1.4, 4)
    beta = np.array([1.0, np.e]) * rng.uniform(0.7, 1.4, 2)
    w = rng.uniform(0.5, 2.0, d)
    return X, alpha, beta, w, Y


CASES = [([0], 1.0), ([0], D / Q), ([0, N1], 1.0), ([0, N1], D / Q)]


def central_fd(f, x, rel=1e-6):
    """Central differences of scalar f at array x (any shape), step relative to |x_i|."""
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        h = rel * max(1.0, abs(x[i]))
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        g[i] = (f(xp) - f(xm)) / (2 * h)
    return g


def assert_grad_close(g, fd, name, rtol=1e-5):
    # per entry, relative to the entry or (for entries near 0) to the group's scale
    scale = np.abs(g).max()
    err = np.abs(g - fd) / np.maximum(np.abs(g), 1e-3 * scale)
    assert err.max() < rtol, f"{name}: max rel err {err.max():.2e}"


# ----------------------------------------------------------------------------- gradients
@pytest.mark.parametrize("starts,lam", CASES)
def test_gradient_natural_params(starts, lam):
    X, a, b, w, Y = problem()
    L, gX, ga, gb, gw = neg_log_posterior_and_grad(X, a, b, w, Y, starts, lam)
    def f(**kw):
        return neg_log_posterior(kw.get("X", X), kw.get("a", a), kw.get("b", b), kw.get("w", w), Y, starts, lam)
    assert_grad_close(gX, central_fd(lambda v: f(X=v), X), "X")
    assert_grad_close(ga, central_fd(lambda v: f(a=v), a), "alpha")
    assert_grad_close(gb, central_fd(lambda v: f(b=v), b), "beta")
    assert_grad_close(gw, central_fd(lambda v: f(w=v), w), "w")
    assert L == pytest.approx(f(), rel=1e-12)


@pytest.mark.parametrize("starts,lam", CASES)
def test_gradient_log_params(starts, lam):
    X, a, b, w, Y = problem(seed=1)
    theta = pack_log_params(X, a, b, w)
    L, g = neg_log_posterior_and_grad_log(theta, Y, starts, Q, lam)
    obj = GPDMObjective(Y, starts, lam)
    fd = central_fd(lambda t: obj.log_value_and_grad(t, Q)[0], theta)
    nq = N * Q
    for name, sl in (("X", slice(0, nq)), ("ln alpha", slice(nq, nq + 4)),
                     ("ln beta", slice(nq + 4, nq + 6)), ("ln w", slice(nq + 6, None))):
        assert_grad_close(g[sl], fd[sl], name)
    assert L == pytest.approx(neg_log_posterior(X, a, b, w, Y, starts, lam), rel=1e-12)


def test_pack_roundtrip():
    X, a, b, w, _ = problem()
    X2, a2, b2, w2 = unpack_log_params(pack_log_params(X, a, b, w), N, Q)
    for u, v in ((X, X2), (a, a2), (b, b2), (w, w2)):
        np.testing.assert_allclose(u, v, rtol=1e-14)


def test_gradient_tiny_kernel_noise_and_kappa():
    # far from the presets: sharp RBFs, little noise, a tight w prior
    X, a, b, w, Y = problem(seed=3)
    a = np.array([3.0, 5.0, 0.5, 50.0])
    b = np.array([4.0, 80.0])
    obj = GPDMObjective(Y, [0, N1], lam=2.0, kappa=0.7)
    theta = obj.pack(X, a, b, w)
    _, g = obj.log_value_and_grad(theta, Q)
    fd = central_fd(lambda t: obj.log_value_and_grad(t, Q)[0], theta)
    assert_grad_close(g, fd, "all")


# ----------------------------------------------------------------------------- the formula
def naive_objective(X, alpha, beta, w, Y, starts, lam, kappa=1e3):
    """docs/method.md section 2 written out with loops, explicit inverses and slogdet."""
    n, d = Y.shape
    q = X.shape[1]
    KY = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            KY[i, j] = np.exp(-beta[0] / 2 * np.sum((X[i] - X[j]) ** 2)) + (i == j) / beta[1]
    W2 = np.diag(w**2)
    L_Y = d / 2 * np.linalg.slogdet(KY)[1] + 0.5 * np.trace(np.linalg.inv(KY) @ Y @ W2 @ Y.T) - n * np.sum(np.log(w))
    # pairs (t, t+1) inside each sequence [s_k, s_{k+1})
    bounds = list(starts) + [n]
    pairs = [(t, t + 1) for k in range(len(starts)) for t in range(bounds[k], bounds[k + 1] - 1)]
    Xin = np.array([X[i] for i, _ in pairs]).reshape(-1, q)
    Xout = np.array([X[j] for _, j in pairs]).reshape(-1, q)
    m = len(pairs)
    KX = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            KX[i, j] = (alpha[0] * np.exp(-alpha[1] / 2 * np.sum((Xin[i] - Xin[j]) ** 2))
                        + alpha[2] * Xin[i] @ Xin[j] + (i == j) / alpha[3])
    L_X = sum(0.5 * X[s] @ X[s] for s in starts)
    if m:
        L_X += q / 2 * np.linalg.slogdet(KX)[1] + 0.5 * np.trace(np.linalg.inv(KX) @ Xout @ Xout.T)
    L_p = np.sum(np.log(alpha)) + np.sum(np.log(beta)) + np.sum(w**2) / (2 * kappa**2)
    return L_Y + lam * L_X + L_p, KX, pairs


@pytest.mark.parametrize("starts", [[0], [0, 5], [0, 4, 7], [0, 8]])
@pytest.mark.parametrize("lam", [1.0, 3.0])
def test_objective_matches_naive(starts, lam):
    X, a, b, w, Y = problem(seed=2, n=9, d=4, q=2)
    ref, KX, pairs = naive_objective(X, a, b, w, Y, starts, lam, kappa=2.0)
    assert neg_log_posterior(X, a, b, w, Y, starts, lam, kappa=2.0) == pytest.approx(ref, rel=1e-11, abs=1e-11)
    assert neg_log_posterior_and_grad(X, a, b, w, Y, starts, lam, 2.0)[0] == pytest.approx(ref, rel=1e-11, abs=1e-11)
    # K_X is (N - |S|) square and matches the kernel module on X_in
    in_idx, out_idx, _ = dynamics_indices(9, starts)
    assert KX.shape == (9 - len(starts),) * 2 and len(in_idx) == 9 - len(starts)
    np.testing.assert_allclose(kernels.dyn_kernel(X[in_idx], a)[0], KX, rtol=1e-12)
    assert list(zip(in_idx, out_idx)) == pairs


def test_no_dynamics_pair_crosses_the_boundary():
    in_idx, out_idx, s = dynamics_indices(N, [0, N1])
    pairs = set(zip(in_idx.tolist(), out_idx.tolist()))
    assert (N1 - 1, N1) not in pairs and len(pairs) == N - 2
    assert all(j == i + 1 for i, j in pairs)
    # A then B, or B then A: the same model (the same set of dynamics pairs, the same points).
    # A pair across the boundary would be (a_last, b_first) in one order and (b_last, a_first)
    # in the other, so the two objectives would differ.
    X, a, b, w, Y = problem(seed=4)
    perm = np.r_[N1:N, 0:N1]
    L_ab = neg_log_posterior(X, a, b, w, Y, [0, N1], 2.0)
    L_ba = neg_log_posterior(X[perm], a, b, w, Y[perm], [0, N - N1], 2.0)
    assert L_ab == pytest.approx(L_ba, rel=1e-12)
    # ...whereas as one sequence the boundary pair is there and the order matters
    assert neg_log_posterior(X, a, b, w, Y, [0], 2.0) != pytest.approx(neg_log_posterior(X[perm], a, b, w, Y[perm], [0], 2.0))


def test_every_row_a_start_has_no_dynamics_term():
    X, a, b, w, Y = problem(n=4)
    ref, _, pairs = naive_objective(X, a, b, w, Y, [0, 1, 2, 3], 1.0)
    assert pairs == []
    L, gX, ga, gb, gw = neg_log_posterior_and_grad(X, a, b, w, Y, [0, 1, 2, 3])
    assert L == pytest.approx(ref, rel=1e-12)
    np.testing.assert_allclose(ga, 1.0 / a)  # only the prior acts on alpha


@pytest.mark.parametrize("starts", [[], [1], [0, 0], [0, 5, 3], [0, N]])
def test_bad_starts_rejected(starts):
    with pytest.raises(ValueError):
        dynamics_indices(N, starts)


def test_bad_parameters_rejected():
    X, a, b, w, Y = problem()
    with pytest.raises(ValueError):
        neg_log_posterior(X, -a, b, w, Y, [0])
    with pytest.raises(ValueError):
        neg_log_posterior(X[:-1], a, b, w, Y, [0])
    with pytest.raises(ValueError):
        neg_log_posterior(X, a, b, w[:-1], Y, [0])


def test_repeated_evaluation_reuses_buffers_safely():
    X, a, b, w, Y = problem()
    obj = GPDMObjective(Y, [0, N1])
    first = obj.value_and_grad(X, a, b, w)
    obj.value_and_grad(X + 1.0, a * 2, b, w)  # overwrites the work arrays
    again = obj.value_and_grad(X, a, b, w)
    for u, v in zip(first, again):
        np.testing.assert_array_equal(u, v)


# ----------------------------------------------------------------------------- the fit
def circle_data(n=30, noise=0.05, seed=0):
    """Poses that are smooth functions of one angle: a clear 1-D (periodic) structure."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    # the circle (cos t, sin t) dominates, so PCA's first two components find it
    F = np.column_stack([np.cos(t), np.sin(t), 0.5 * np.cos(2 * t), 0.5 * np.sin(2 * t),
                         0.3 * np.sin(t) ** 2, 0.3 * np.cos(3 * t)])
    Y = F + noise * np.random.default_rng(seed).standard_normal(F.shape)
    mean = Y.mean(axis=0)
    return Y - mean, mean


A0, B0 = np.array([0.9, 1.0, 0.1, np.e]), np.array([1.0, np.e])
BOX = (1e-2, 1e2)


def test_fit_converges_on_1d_structure():
    Yc, _ = circle_data()
    X0 = PCA(2).fit_transform(Yc)
    seen = []
    fit = fit_gpdm(Yc, X0, [0], A0, B0, np.ones(6), lam=1.0,
                   bounds={"alpha": BOX, "beta": BOX, "w": BOX},
                   max_iter=5000, gtol=1e-3, ftol=0.0, progress=lambda k, L: seen.append((k, L)))
    assert fit.stop_reason == "converged", fit.message
    tr = np.array(fit.objective_trace)
    assert len(tr) == fit.n_iter + 1 and tr[-1] < tr[0] - 100
    assert np.all(np.diff(tr) <= 1e-9 * np.abs(tr[:-1]).max())  # monotone decrease
    assert fit.objective == pytest.approx(tr[-1], rel=1e-10)
    assert [k for k, _ in seen] == list(range(fit.n_iter + 1))
    for v in (fit.alpha, fit.beta, fit.w):
        assert np.all(v >= BOX[0] * (1 - 1e-9)) and np.all(v <= BOX[1] * (1 + 1e-9))
    # the latent path is a closed loop: neighbours in time stay close in latent space
    steps = np.linalg.norm(np.diff(np.vstack([fit.X, fit.X[:1]]), axis=0), axis=1)
    assert steps.max() < 0.5 * np.ptp(fit.X, axis=0).max()


def test_fit_max_iter_and_determinism():
    Yc, _ = circle_data(n=24)
    Y2 = np.vstack([Yc[:12], Yc[12:]])
    X0 = PCA(3).fit_transform(Y2)
    fits = [fit_gpdm(Y2, X0, [0, 12], A0, B0, np.ones(6), lam=2.0, bounds=None, max_iter=2, gtol=1e-6)
            for _ in range(2)]
    f = fits[0]
    assert f.stop_reason == "max_iter" and f.n_iter == 2 and len(f.objective_trace) == 3
    assert f.objective_trace[2] < f.objective_trace[0]
    np.testing.assert_array_equal(fits[0].X, fits[1].X)
    assert fits[0].objective_trace == fits[1].objective_trace


def test_fit_respects_per_entry_bounds():
    Yc, _ = circle_data(n=20)
    X0 = PCA(2).fit_transform(Yc)
    bounds = {"alpha": [(0.5, 2.0), (0.5, 2.0), (0.05, 0.2), (1.0, 5.0)], "beta": (0.5, 3.0), "w": (None, None)}
    fit = fit_gpdm(Yc, X0, [0], A0, B0, np.ones(6), bounds=bounds, max_iter=300)
    lo, hi = np.array([0.5, 0.5, 0.05, 1.0]), np.array([2.0, 2.0, 0.2, 5.0])
    assert np.all(fit.alpha >= lo * (1 - 1e-9)) and np.all(fit.alpha <= hi * (1 + 1e-9))
    assert np.all(fit.beta >= 0.5 * (1 - 1e-9)) and np.all(fit.beta <= 3.0 * (1 + 1e-9))
    assert np.isclose(fit.alpha[3], 5.0)  # the dynamics noise precision runs to its bound
    assert fit.stop_reason in {"converged", "ftol", "max_iter"}


def test_fit_rejects_start_outside_bounds_and_bad_bounds():
    Yc, _ = circle_data(n=10)
    X0 = PCA(2).fit_transform(Yc)
    with pytest.raises(ValueError, match="outside"):
        fit_gpdm(Yc, X0, [0], A0, B0, np.ones(6), bounds={"alpha": (1.0, 2.0)})
    with pytest.raises(ValueError):
        fit_gpdm(Yc, X0, [0], A0, B0, np.ones(6), bounds={"beta": [(0.1, 10)] * 3})


# ----------------------------------------------------------------------------- prediction
def fitted_map(beta2=1e4, n=20):
    """A map with latents on a circle and small observation noise."""
    Yc, mean = circle_data(n=n, noise=0.0)
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    X = np.column_stack([np.cos(t), np.sin(t)])
    return GPDMMap(X, [10.0, beta2], np.full(6, 1.5), Yc, mean), X, Yc, mean


def test_mean_reproduces_training_poses():
    gp, X, Yc, mean = fitted_map()
    np.testing.assert_allclose(gp.mean(X), Yc + mean, atol=1e-2)
    assert gp.mean(X[3]).shape == (6,)
    far = gp.mean(np.array([[50.0, 50.0]]))
    np.testing.assert_allclose(far[0], mean, atol=1e-12)  # falls back to the mean pose


def test_variance_small_on_data_and_one_far_away():
    gp, X, _, _ = fitted_map()
    v = gp.variance(X)
    assert v.shape == (20,) and v.max() < 1e-3
    mid = gp.variance(np.array([[0.0, 0.0]]))[0]
    assert 1e-3 < mid < 1.0
    assert gp.variance(np.array([[40.0, -40.0]]))[0] == pytest.approx(1.0, abs=1e-12)
    assert gp.variance(np.array([40.0, -40.0]), include_noise=True) == pytest.approx(1.0 + 1e-4, abs=1e-12)


def test_mean_jacobian_and_variance_grad_vs_fd():
    gp, X, _, _ = fitted_map(beta2=100.0)
    for x in (np.array([0.3, -0.8]), np.array([1.1, 0.2])):
        J = gp.mean_jacobian(x)
        assert J.shape == (6, 2)
        h = 1e-6
        fd = np.column_stack([(gp.mean(x + h * e) - gp.mean(x - h * e)) / (2 * h) for e in np.eye(2)])
        np.testing.assert_allclose(J, fd, rtol=1e-6, atol=1e-8)
        fdv = np.array([(gp.variance(x + h * e) - gp.variance(x - h * e)) / (2 * h) for e in np.eye(2)])
        np.testing.assert_allclose(gp.variance_grad(x), fdv, rtol=1e-6, atol=1e-8)


def test_map_from_fit():
    Yc, mean = circle_data(n=16)
    X0 = PCA(2).fit_transform(Yc)
    fit = fit_gpdm(Yc, X0, [0], A0, B0, np.ones(6), bounds={"alpha": BOX, "beta": BOX, "w": BOX}, max_iter=300)
    gp = GPDMMap.from_fit(fit, Yc, mean)
    # the fitted map reproduces its training poses to within the learnt noise level
    rms = np.sqrt(np.mean((gp.mean(fit.X) - (Yc + mean)) ** 2))
    assert rms < 0.1 * np.sqrt(np.mean(Yc**2))
