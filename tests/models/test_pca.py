"""PCA: reconstruction, ordering, orthonormality and deterministic signs."""

import numpy as np
import pytest

from lsopa_cli.models.pca import PCA


def low_rank(n=40, d=7, rank=3, seed=0):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, rank)) @ rng.standard_normal((rank, d)) * [3, 2, 1, 1, 1, 1, 1] + 5.0


def test_inverse_transform_recovers_data_at_full_rank():
    Y = low_rank()
    pca = PCA(3).fit(Y)
    Z = pca.transform(Y)
    assert Z.shape == (40, 3) and pca.components_.shape == (3, 7) and pca.mean_.shape == (7,)
    np.testing.assert_allclose(pca.inverse_transform(Z), Y, atol=1e-10)
    np.testing.assert_allclose(pca.explained_variance_ratio_.sum(), 1.0, atol=1e-12)


def test_fit_returns_self_and_two_components_are_the_best_rank_2_fit():
    Y = low_rank()
    pca = PCA(2)
    assert pca.fit(Y) is pca
    # Eckart-Young: the rank-2 reconstruction misses exactly the smallest singular value's energy
    centred = Y - Y.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    miss = np.sum((pca.inverse_transform(pca.fit_transform(Y)) - Y) ** 2)
    np.testing.assert_allclose(miss, np.sum(s[2:] ** 2), rtol=1e-9)


def test_explained_variance_sorted_and_equals_covariance_eigenvalues():
    Y = np.random.default_rng(1).standard_normal((50, 6)) * [5, 1, 3, 0.5, 2, 4]
    pca = PCA().fit(Y)
    ev = pca.explained_variance_
    assert pca.n_components_ == 6 and np.all(np.diff(ev) <= 0)
    np.testing.assert_allclose(ev, np.sort(np.linalg.eigvalsh(np.cov(Y.T)))[::-1], rtol=1e-10)
    np.testing.assert_allclose(pca.components_ @ pca.components_.T, np.eye(6), atol=1e-12)
    # the variance of the latents along each component is that component's variance
    np.testing.assert_allclose(pca.transform(Y).var(axis=0, ddof=1), ev, rtol=1e-10)


def test_signs_are_deterministic():
    Y = low_rank(seed=2)
    pca = PCA(3).fit(Y)
    C = pca.components_
    big = np.argmax(np.abs(C), axis=1)
    assert np.all(C[np.arange(3), big] > 0)  # largest |loading| positive
    # negated (or reordered) data give the same components, so latents repeat
    np.testing.assert_allclose(PCA(3).fit(-Y).components_, C, atol=1e-12)
    np.testing.assert_allclose(PCA(3).fit(Y[::-1]).components_, C, atol=1e-12)
    np.testing.assert_array_equal(PCA(3).fit(Y).transform(Y), pca.transform(Y))


@pytest.mark.parametrize("q", [0, 8, -1])
def test_bad_n_components(q):
    with pytest.raises(ValueError):
        PCA(q).fit(low_rank())


def test_bad_input_shape():
    with pytest.raises(ValueError):
        PCA(1).fit(np.ones(5))


def test_transform_before_fit_is_a_clear_error():
    from lsopa_cli.models.pca import NotFittedError

    with pytest.raises(NotFittedError, match="not fitted"):
        PCA(2).transform(low_rank())
    with pytest.raises(NotFittedError):
        PCA(2).inverse_transform(np.zeros((3, 2)))
