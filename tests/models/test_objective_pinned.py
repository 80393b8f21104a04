"""The fused objective (symm/syrk on one triangle, half-triangle exp, contractions from two
products) gives the values of the earlier implementation, which formed K^-1, G and r2 in full.

The numbers below were printed ONCE by the earlier implementation (commit d36f193, before the
objective was fused) for these two problems; they are not computed by the code under test.
N = 40 takes the trtri route of the inverse, N = 130 the potri route (linalg.POTRI_MIN = 100).
"""

import numpy as np
import pytest

from lsopa_cli.models.objective import GPDMObjective


def problem(n, d, seed):
    rng = np.random.default_rng(seed)
    X = np.cumsum(rng.standard_normal((n, 3)), axis=0) * 0.3 + 2.0   # off the origin on purpose
    Y = np.tanh(X @ rng.standard_normal((3, d))) + 0.1 * rng.standard_normal((n, d))
    Y -= Y.mean(axis=0)
    alpha = np.array([0.9, 1.0, 0.1, np.e]) * rng.uniform(0.7, 1.4, 4)
    beta = np.array([1.0, np.e]) * rng.uniform(0.7, 1.4, 2)
    w = rng.uniform(0.5, 2.0, d)
    return X, alpha, beta, w, Y


PINNED = {
    (40, 7, 3, (0, 25)): dict(
        L=-129.82463084815046,
        gX_rows=[[6.411249437104796, 3.7509933521238006, 4.664883009421984],
                 [-6.828480791106448, 2.057810004034785, 3.8834733492225313],
                 [2.9397719116520413, 3.713824886293871, -3.9444326377642396]],
        gX_abs=361.15497662813425,
        ga=[17.989029201114878, 27.117947739212084, -21.145586536145025, -33.94408875147018],
        gb=[23.99696510009617, -28.805231762527438],
        gw3=[-32.95777058111263, -29.975823921192998, -35.2248346267649], gw_abs=192.60848210104317),
    (130, 9, 4, (0, 70)): dict(
        L=-938.9708705597975,
        gX_rows=[[2.958770363271503, 13.49815227916496, 10.709685004784477],
                 [-1.7310258699845464, -0.30470134938828886, 7.59531047833204],
                 [-2.380407942598198, -4.517167865294034, -5.432597635025057]],
        gX_abs=1379.6660892775435,
        ga=[109.60982006891936, 122.1186970525615, -54.12308391186303, -129.29078229568293],
        gb=[138.0542775926853, -141.28108082958744],
        gw3=[-60.38618289779125, -74.44006300575113, -65.14547635561581], gw_abs=610.1516063242801),
}


@pytest.mark.parametrize("key", list(PINNED))
def test_objective_and_gradient_match_the_pinned_earlier_values(key):
    n, d, seed, starts = key
    ref = PINNED[key]
    X, a, b, w, Y = problem(n, d, seed)
    obj = GPDMObjective(Y, list(starts), lam=d / 3)
    L, gX, ga, gb, gw = obj.value_and_grad(X, a, b, w)
    close = dict(rtol=1e-10, atol=0)
    np.testing.assert_allclose(L, ref["L"], **close)
    np.testing.assert_allclose(gX[[0, n // 2, -1]], ref["gX_rows"], **close)
    np.testing.assert_allclose(np.abs(gX).sum(), ref["gX_abs"], **close)
    np.testing.assert_allclose(ga, ref["ga"], **close)
    np.testing.assert_allclose(gb, ref["gb"], **close)
    np.testing.assert_allclose(gw[:3], ref["gw3"], **close)
    np.testing.assert_allclose(np.abs(gw).sum(), ref["gw_abs"], **close)
    # the value-only path (Cholesky solves, full K) agrees with the fused one
    np.testing.assert_allclose(obj.value(X, a, b, w), ref["L"], **close)
    # repeated calls reuse the work buffers: same numbers again
    again = obj.value_and_grad(X, a, b, w)
    assert again[0] == L and np.array_equal(again[1], gX) and np.array_equal(again[2], ga)
