"""Tests of the safe transfer-function parser (hinfdesign.synthesis.tf_expression)."""

import re

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.tf_expression import parse_rational, parse_tf
from hinfdesign.paper.weights import sensitivity_weight


def test_paper_weight_expression_equals_eq20():
    # Eq. (20) with omega_a = 15, b = 45, built independently by hinfdesign.paper.weights.
    num, den = parse_rational("(s/15+1)^3/(s^2*(s/45+1))")
    reference = sensitivity_weight(15.0, 45.0)
    ref_num = np.squeeze(reference.num[0][0]) / reference.den[0][0][0]
    ref_den = np.squeeze(reference.den[0][0]) / reference.den[0][0][0]
    np.testing.assert_allclose(num, ref_num, rtol=1e-14)
    np.testing.assert_allclose(den, ref_den, rtol=1e-14)


@pytest.mark.parametrize("text, num, den", [
    ("2s+1", [2.0, 1.0], [1.0]),                 # implicit multiplication: a number directly before s
    ("(s+1)(s+2)", [1.0, 3.0, 2.0], [1.0]),      # s^2 + 3 s + 2 by hand
    ("s(s+2)", [1.0, 2.0, 0.0], [1.0]),
    ("10(s+1)^2", [10.0, 20.0, 10.0], [1.0]),    # binds like *: power first, 10 (s^2 + 2 s + 1)
    ("2s/4", [0.5, 0.0], [1.0]),                 # (2 s)/4: the product before any '/'
    ("1/(2s)", [0.5], [1.0, 0.0]),
    ("-2e3s", [-2000.0, 0.0], [1.0]),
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


def test_unary_minus_binds_looser_than_power():
    # (-s^2+1)/(s+2)^2 = (1-s)(1+s)/(s+2)^2: zeros at s = +-1 (not +-j), double pole at -2.
    num, den = parse_rational("(-s^2+1)/(s+2)^2")
    np.testing.assert_allclose(np.sort(np.roots(num)), [-1.0, 1.0])
    np.testing.assert_allclose(den, [1.0, 4.0, 4.0])


@pytest.mark.parametrize("text, why", [
    ("1.2.3", "malformed number"), ("2e", "malformed number"), ("1e5e3", "malformed number"),
    ("1 2", "two numbers in a row"), ("s^s", "constant integer"), ("s^(1/2)", "constant integer"),
    ("1e300*s", "magnitude"), ("1e-320+s", "magnitude"),
])
def test_rejects_malformed_numbers_and_exponents(text, why):
    with pytest.raises(InvalidArgumentError, match=why):
        parse_rational(text)


@pytest.mark.parametrize("text", ["(" * 200 + "s" + ")" * 200, "-" * 300 + "s", "s" + "^1" * 200])
def test_deep_nesting_is_refused_by_name_not_by_recursion(text):
    with pytest.raises(InvalidArgumentError, match=r"^--w2=.*nested more than 100 levels"):
        parse_rational(text, name="--w2")


def test_nesting_within_the_bound_is_parsed():
    num, den = parse_rational("(" * 90 + "s+1" + ")" * 90)
    np.testing.assert_allclose(num, [1.0, 1.0])
    np.testing.assert_allclose(den, [1.0])


@pytest.mark.parametrize("text, position, rewrite", [
    ("s 2", 2, "'s*2'"), ("2 s", 2, "'2*s'"), ("s2", 1, "'s*2'"), ("ss", 1, "'s*s'"),
    ("(s+1)2", 5, "'(s+1)*2'"), ("3*(s+1) (s+2)", 8, "'(s+1)*(s+2)'"),
])
def test_juxtaposition_other_than_a_coefficient_is_refused_at_its_position(text, position, rewrite):
    with pytest.raises(InvalidArgumentError, match=rf"^--w1='{re.escape(text)}' is invalid: .*missing '\*' "
                                                   rf".* at position {position}: write {re.escape(rewrite)}"):
        parse_rational(text, name="--w1")


@pytest.mark.parametrize("text, divided, multiplied", [
    ("1/2s", "1/(2*s)", "1/2*s"),
    ("1/(s+1)(s+2)", "1/((s+1)*(s+2))", "1/(s+1)*(s+2)"),
    ("s/4(s+1)^2", "s/(4*(s+1)^2)", "s/4*(s+1)^2"),
])
def test_implicit_product_after_a_division_is_refused_with_both_readings(text, divided, multiplied):
    with pytest.raises(InvalidArgumentError, match="ambiguous") as caught:
        parse_rational(text, name="--w1")
    message = str(caught.value)
    assert message.startswith(f"--w1='{text}' is invalid")
    assert f"'{divided}' to divide by the product" in message and f"'{multiplied}' to multiply" in message
    # Both spellings the message offers parse, to the two readings (checked at s = 2 by hand for the first:
    # 1/(2 s) = 1/4 and s/2 = 1).
    for spelling in (divided, multiplied):
        parse_rational(spelling)
    if text == "1/2s":
        for spelling, value in ((divided, 0.25), (multiplied, 1.0)):
            num, den = parse_rational(spelling)
            assert np.polyval(num, 2.0) / np.polyval(den, 2.0) == pytest.approx(value)
