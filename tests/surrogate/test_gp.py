"""GPRegressor: scikit-learn conventions, fast predictive == scikit-learn, accuracy, coverage."""

import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from csrom.surrogate import transforms
from csrom.surrogate.gp import GPRegressor
from fe_core.errors import InputError


def f2(X):
    return 700.0 - 3.0 * X[:, 0] - 0.4 * (X[:, 1] - 293.0) + 10.0 * np.sin(X[:, 0] / 12.0)


def data(n=30, noise=1.0, seed=0):
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(10, 80, n), rng.uniform(293, 600, n), np.full(n, 90.0)])
    return X, f2(X) + noise * rng.standard_normal(n)


def fit(X, y, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return GPRegressor(random_state=0, **kw).fit(X, y)


def test_conventions():
    X, y = data()
    gp = GPRegressor(n_restarts_optimizer=0, random_state=1)
    assert gp.get_params()["n_restarts_optimizer"] == 0
    with pytest.raises(NotFittedError):
        gp.predict(X)
    assert gp.fit(X, y) is gp
    for attr in ("lo_", "hi_", "active_", "alpha_", "L_inv_", "length_scale_", "constant_"):
        assert hasattr(gp, attr)
    assert gp.active_.tolist() == [True, True, False]  # constant angle is not a GP dimension
    assert gp.length_scale_.shape == (2,)
    assert not hasattr(clone(gp), "alpha_")


@pytest.mark.parametrize("nu", [0.5, 1.5, 2.5, np.inf])
@pytest.mark.parametrize("transform", ["identity", "log"])
def test_own_predictive_equals_sklearn(nu, transform):
    X, y = data(noise=3.0)
    gp = fit(X, y, nu=nu, target_transform=transform, n_restarts_optimizer=0)
    Q = np.vstack([data(200, seed=5)[0], X[:5]])  # includes training points (r = 0)
    mu, sd = gp.predict_latent(Q)
    mu_s, sd_s = gp.predict_sklearn(Q)
    np.testing.assert_allclose(mu, mu_s, rtol=1e-8, atol=0)
    np.testing.assert_allclose(sd, sd_s, rtol=1e-8, atol=0)


def test_recovers_smooth_function_and_covers():
    X, y = data(n=40, noise=1.0)
    gp = fit(X, y, n_restarts_optimizer=1)
    Q, _ = data(500, noise=0.0, seed=9)
    Q[:, 0] = np.clip(Q[:, 0], 15, 75)  # inside the design
    truth = f2(Q)
    pred, sd = gp.predict(Q, return_std=True)
    rmse = np.sqrt(np.mean((pred - truth) ** 2))
    assert rmse < 2.0, rmse  # of a ~300 m/s range, noise 1 m/s
    noisy = truth + np.random.default_rng(2).standard_normal(truth.size)
    lo, hi = gp.predict_interval(Q)
    cover = np.mean((noisy >= lo) & (noisy <= hi))
    assert 0.85 <= cover <= 1.0, cover
    assert np.all(sd > 0)


def test_log_transforms_keep_positive_and_roundtrip():
    rng = np.random.default_rng(0)
    X = rng.uniform(0, 1, (25, 1))
    y = 1.02 + 0.3 * X[:, 0] ** 2
    for name in ("log", "log_minus_one"):
        gp = fit(X, y, target_transform=name, n_restarts_optimizer=0)
        lo, hi = gp.predict_interval(np.linspace(-1, 2, 50)[:, None])
        assert np.all(lo > (1.0 if name == "log_minus_one" else 0.0))
        z = transforms.forward(name, y)
        np.testing.assert_allclose(transforms.inverse(name, z), y, rtol=1e-12)
    with pytest.raises(InputError):
        fit(X, y - 1.5, target_transform="log")


@pytest.mark.parametrize(
    ("kw", "X", "y", "field"),
    [
        ({"nu": 2.0}, np.eye(3), np.ones(3), "nu"),
        ({"target_transform": "sqrt"}, np.eye(3), np.ones(3), "target_transform"),
        ({}, np.ones((4, 2)), np.arange(4.0), "X"),  # nothing varies
        ({}, np.eye(3), np.array([1.0, np.nan, 2.0]), "y"),
        ({}, np.eye(3)[:1], np.ones(1), "X"),
    ],
)
def test_bad_inputs(kw, X, y, field):
    with pytest.raises(InputError) as e:
        GPRegressor(**kw).fit(X, y)
    assert e.value.field == field


def test_predict_wrong_width():
    X, y = data()
    gp = fit(X, y, n_restarts_optimizer=0)
    with pytest.raises(InputError):
        gp.predict(X[:, :2])


@pytest.mark.parametrize("nu", [0.5, 1.5, 2.5, np.inf])
def test_fused_correlation_block_equals_numpy(nu):
    """The batch kernel (numba, rows in parallel) against distances + matern."""
    from csrom.surrogate import kernel

    rng = np.random.default_rng(1)
    a, b = rng.random((700, 3)) * 4.0, rng.random((30, 3)) * 4.0
    out = np.empty((700, 30))
    kernel.correlation_block(a, b, kernel._NU_CODE[nu], out)
    np.testing.assert_allclose(out, kernel.matern(kernel.distances(a, b), nu), rtol=1e-13, atol=0)


def test_batch_predictive_equals_the_single_row_path():
    """Rows above the batch threshold (numba block) give the same predictive as row by row."""
    gp = fit(*data())
    rng = np.random.default_rng(2)
    X = np.column_stack([rng.uniform(lo, hi, 600) for lo, hi in zip(gp.lo_, gp.hi_, strict=True)])
    mu, sd = gp.predict_latent(X)
    one = np.array([gp.predict_latent(X[i : i + 1]) for i in range(0, 600, 37)])[:, :, 0]
    np.testing.assert_allclose(mu[::37], one[:, 0], rtol=1e-10)  # BLAS block vs row sums
    np.testing.assert_allclose(sd[::37], one[:, 1], rtol=1e-8)  # var = c - |v|^2 cancels
