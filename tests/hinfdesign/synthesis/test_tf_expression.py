"""Tests of the safe transfer-function parser (hinfdesign.tf_expression)."""

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.tf_expression import parse_rational, parse_tf
from hinfdesign.paper.weights import sensitivity_weight


def test_paper_weight_expression_equals_eq20():
    # Eq. (20) with omega_a = 15, b = 45, built independently by hinfdesign.weights.
    num, den = parse_rational("(s/15+1)^3/(s^2*(s/45+1))")
    reference = sensitivity_weight(15.0, 45.0)
    ref_num = np.squeeze(reference.num[0][0]) / reference.den[0][0][0]
    ref_den = np.squeeze(reference.den[0][0]) / reference.den[0][0][0]
    np.testing.assert_allclose(num, ref_num, rtol=1e-14)
    np.testing.assert_allclose(den, ref_den, rtol=1e-14)


@pytest.mark.parametrize("text, num, den", [
    ("2s+1", [2.0, 1.0], [1.0]),                 # implicit multiplication
    ("(s+1)(s+2)", [1.0, 3.0, 2.0], [1.0]),      # s^2 + 3 s + 2 by hand
    ("1/(s+1)+1/(s+1)", [2.0], [1.0, 1.0]),      # same denominators are added directly
    ("s^-2", [1.0], [1.0, 0.0, 0.0]),
    ("-3*s**2/s", [-3.0, 0.0], [1.0]),           # common factor s cancelled exactly
    ("1 - 1/s", [1.0, -1.0], [1.0, 0.0]),
])
def test_small_expressions(text, num, den):
    got_num, got_den = parse_rational(text)
    np.testing.assert_allclose(got_num, num)
    np.testing.assert_allclose(got_den, den)


@pytest.mark.parametrize("text", ["", "s+", "__import__('os')", "s^0.5", "1/0", "(s+1", "s)", "x", "s^999",
                                  "1/(s-s)"])
def test_rejects_what_is_not_a_rational_expression(text):
    with pytest.raises(InvalidArgumentError, match="expression"):
        parse_rational(text)


def test_parse_tf_returns_a_transfer_function():
    system = parse_tf("1/(s+2)")
    assert complex(system(0)) == pytest.approx(0.5)
