"""bondcontact.surrogate.bspline.TensorSpline: scipy's NdBSpline values, evaluated a few axes at a time.

The two evaluations sum the same products of coefficients and basis values in another order, so they agree to
round-off: with O(1) coefficients and a partition of unity per axis a value is a convex combination of at most
4^5 coefficients, and a few ulps of each term bound the difference by about 1e-15 times the number of terms;
1e-13 absolute leaves a margin of 100 over the 5-D cubic case's 384 nonzero terms."""

import numpy as np
import pytest
from scipy.interpolate import NdBSpline

from bondcontact.surrogate import bspline
from bondcontact.surrogate.bspline import TensorSpline


def _spline(shape, degrees, trailing=(), seed=0):
    rng = np.random.default_rng(seed)
    knots = []
    for n, k in zip(shape, degrees):
        inner = np.sort(rng.uniform(0.0, 1.0, n - k - 1))
        knots.append(np.r_[[0.0] * (k + 1), inner, [1.0] * (k + 1)])
    return tuple(knots), rng.standard_normal((*shape, *trailing))


@pytest.mark.parametrize("shape,degrees,trailing", [
    ((20, 9, 7, 5), (3, 3, 3, 3), ()),          # the normal atlas's main spline
    ((20, 11, 10, 3), (3, 3, 3, 2), (4,)),      # the lateral atlas's four loads stacked
    ((9, 9, 5, 3, 2), (3, 3, 3, 2, 1), (5,)),   # the unequal-radius factor's five
    ((6, 5, 4, 3), (3, 2, 1, 2), (2, 3)),       # two trailing dimensions, mixed degrees
])
def test_same_values_as_scipy(shape, degrees, trailing):
    t, c = _spline(shape, degrees, trailing)
    rng = np.random.default_rng(1)
    # more points than a block, some on the end knots and some outside (extrapolated by both)
    x = rng.uniform(-0.05, 1.05, (bspline.BLOCK + 123, len(shape)))
    x[:7] = 0.0
    x[7:14] = 1.0
    ours, theirs = TensorSpline(t, c, degrees), NdBSpline(t, c, degrees)
    a, b = ours(x), theirs(x)
    assert a.shape == b.shape == (len(x), *trailing)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * max(1.0, np.abs(b).max()))
    # points of any leading shape, as NdBSpline takes them
    np.testing.assert_allclose(ours(x[:24].reshape(2, 3, 4, -1)), theirs(x[:24].reshape(2, 3, 4, -1)), rtol=0,
                               atol=1e-13 * max(1.0, np.abs(b).max()))


def test_no_extrapolation_gives_nan_where_scipy_does():
    t, c = _spline((8, 6, 5, 4), (3, 3, 2, 3))
    x = np.random.default_rng(2).uniform(-0.2, 1.2, (500, 4))
    a = TensorSpline(t, c, (3, 3, 2, 3), extrapolate=False)(x)
    b = NdBSpline(t, c, (3, 3, 2, 3), extrapolate=False)(x)
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    assert np.isnan(b).any() and np.isfinite(b).any()
    np.testing.assert_allclose(a[np.isfinite(b)], b[np.isfinite(b)], rtol=0, atol=1e-13 * np.nanmax(np.abs(b)))


def test_derivatives_and_small_splines_are_scipys_own():
    t, c = _spline((8, 6, 5, 4), (3, 3, 2, 3))
    x = np.random.default_rng(3).uniform(0, 1, (50, 4))
    nu = (1, 0, 0, 1)
    np.testing.assert_array_equal(TensorSpline(t, c, (3, 3, 2, 3))(x, nu=nu), NdBSpline(t, c, (3, 3, 2, 3))(x, nu=nu))
    t3, c3 = _spline((8, 6, 5), (3, 3, 2))
    np.testing.assert_array_equal(TensorSpline(t3, c3, (3, 3, 2))(x[:, :3]), NdBSpline(t3, c3, (3, 3, 2))(x[:, :3]))
