"""The frequency scale and polynomial scaling against closed forms (Vieta's formulas, p(omega0 x))."""

import math

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import frequency_scale, geometric_mean_magnitude, scale_polynomial, scaled


def test_one_polynomial_gives_the_same_scale_both_ways():
    # (s + 2)(s + 8) s: nonzero roots 2 and 8, geometric mean 4 (Vieta: |c_lo / c_hi| = 16 over span 2)
    poly = np.polymul(np.polymul([1.0, 2.0], [1.0, 8.0]), [1.0, 0.0])
    assert frequency_scale(poly) == pytest.approx(4.0, rel=1e-15)
    assert frequency_scale(poly, each="root") == pytest.approx(4.0, rel=1e-14)


def test_the_two_weightings_differ_across_polynomials():
    # roots {1} and {10, 10, 10}: per polynomial exp(mean(log 1, log 10)) = sqrt(10);
    # per root exp((log 1 + 3 log 10) / 4) = 10^(3/4)
    p1, p2 = [1.0, 1.0], np.poly([-10.0, -10.0, -10.0])
    assert frequency_scale(p1, p2) == pytest.approx(math.sqrt(10.0), rel=1e-14)
    assert frequency_scale(p1, p2, each="root") == pytest.approx(10.0 ** 0.75, rel=1e-5)  # triple root: ~eps^(1/3)


def test_no_nonzero_root_gives_unit_scale():
    assert frequency_scale([3.0], [1.0, 0.0, 0.0]) == 1.0
    assert frequency_scale([1.0, 0.0], each="root") == 1.0
    assert geometric_mean_magnitude([0.0, math.inf]) == 1.0
    assert geometric_mean_magnitude([-2j, 8.0, 0.0]) == pytest.approx(4.0, rel=1e-15)


def test_unknown_weighting_is_refused():
    with pytest.raises(InvalidArgumentError, match="each"):
        frequency_scale([1.0, 1.0], each="coefficient")


def test_scaling_substitutes_s_equals_omega0_x():
    poly = [2.0, -3.0, 5.0]  # 2 s^2 - 3 s + 5 at s = 10 x: 200 x^2 - 30 x + 5
    np.testing.assert_array_equal(scale_polynomial(poly, 10.0), [200.0, -30.0, 5.0])
    np.testing.assert_allclose(scaled(poly, 10.0), [1.0, -0.15, 0.025], rtol=1e-15)
    x = 0.37
    assert np.polyval(scale_polynomial(poly, 10.0), x) == pytest.approx(np.polyval(poly, 10.0 * x), rel=1e-15)
