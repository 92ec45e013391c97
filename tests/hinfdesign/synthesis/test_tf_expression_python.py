"""The expression parser against Python's own grammar and exact arithmetic.

Random expressions in numbers and s are written in Python syntax (``**`` for
power, in the parser's text randomly ``^``). Python's ``ast.parse`` decides how
each one groups, and :func:`_exact` below evaluates that tree at a point
s0 = a + j b with rational a, b in exact rational arithmetic
(``fractions.Fraction``), so the reference depends neither on the parser nor
on floating point. The parser's coefficients are then evaluated at s0 and must
agree within Horner's round-off bound (Higham, Accuracy and Stability of
Numerical Algorithms, 2nd ed., Eq. 5.3: ``|error| <= gamma_2n sum |c_k| |s0|^k``).
"""

from __future__ import annotations

import ast
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.tf_expression import parse_rational

# gamma_2n for degrees up to about 100, with a margin for the round-off of the
# coefficients themselves (products of many literals exceed 53 bits) and of
# the final normalisation by the leading coefficient.
_TOLERANCE = 1e-10


class _Gauss:
    """An exact complex number a + j b with rational a, b."""

    def __init__(self, re, im=0):
        self.re, self.im = Fraction(re), Fraction(im)

    def __add__(self, other):
        return _Gauss(self.re + other.re, self.im + other.im)

    def __sub__(self, other):
        return _Gauss(self.re - other.re, self.im - other.im)

    def __mul__(self, other):
        return _Gauss(self.re * other.re - self.im * other.im, self.re * other.im + self.im * other.re)

    def __truediv__(self, other):
        norm = other.re**2 + other.im**2
        if norm == 0:
            raise ZeroDivisionError
        return self * _Gauss(other.re / norm, -other.im / norm)

    def __neg__(self):
        return _Gauss(-self.re, -self.im)

    def power(self, k: int):
        out = _Gauss(1)
        for _ in range(abs(k)):
            out = out * self
        return _Gauss(1) / out if k < 0 else out

    def __complex__(self):
        return complex(float(self.re), float(self.im))


def _exact(node, s0: _Gauss) -> _Gauss:
    """Evaluate a Python expression tree of numbers, s, + - * / ** exactly."""
    if isinstance(node, ast.Expression):
        return _exact(node.body, s0)
    if isinstance(node, ast.Constant):
        return _Gauss(Fraction(node.value))
    if isinstance(node, ast.Name) and node.id == "s":
        return s0
    if isinstance(node, ast.UnaryOp):
        value = _exact(node.operand, s0)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp):
        left, right = _exact(node.left, s0), _exact(node.right, s0)
        if isinstance(node.op, ast.Pow):
            assert right.im == 0 and right.re.denominator == 1, "exponents are integers by construction"
            return left.power(int(right.re))
        ops = {ast.Add: _Gauss.__add__, ast.Sub: _Gauss.__sub__, ast.Mult: _Gauss.__mul__,
               ast.Div: _Gauss.__truediv__}
        return ops[type(node.op)](left, right)
    raise AssertionError(f"unexpected node {ast.dump(node)}")


_LITERALS = ("0", "1", "2", "3", "0.5", "1.5", "0.25", "10")
_EXPONENTS = ("0", "1", "2", "3", "-1", "-2", "+2", "(2)", "2**1", "1**3", "(-1)**2")

# Each node is a pair (Python text with "**" marked as "\0", whether it may stand as a power's base).
_leaf = st.sampled_from(_LITERALS + ("s", "s", "s")).map(lambda t: (t, True))


def _extend(children):
    binary = st.tuples(children, st.sampled_from(("+", "-", "*", "/")), children).map(
        lambda t: (f"{t[0][0]} {t[1]} {t[2][0]}", False))
    unary = st.tuples(st.sampled_from(("-", "+")), children).map(lambda t: (f"{t[0]}{t[1][0]}", False))
    paren = children.map(lambda c: (f"({c[0]})", True))
    power = st.tuples(children.filter(lambda c: c[1]), st.sampled_from(_EXPONENTS)).map(
        lambda t: (f"{t[0][0]}\0{t[1].replace('**', chr(0))}", False))
    return binary | unary | paren | power


_expressions = st.recursive(_leaf, _extend, max_leaves=10).map(lambda node: node[0])
_points = st.tuples(st.integers(-12, 12), st.integers(1, 12), st.booleans()).map(
    lambda t: _Gauss(Fraction(t[0], 4), Fraction(t[1], 4) * (1 if t[2] else -1)))


@settings(max_examples=400, deadline=None)
@given(_expressions, _points, st.data())
def test_parser_agrees_with_python_arithmetic(marked, s0, data):
    python_text = marked.replace("\0", "**")
    parser_text = "".join(part + (data.draw(st.sampled_from(("**", "^"))) if i < marked.count("\0") else "")
                          for i, part in enumerate(marked.split("\0")))
    try:
        reference = _exact(ast.parse(python_text, mode="eval"), s0)
    except ZeroDivisionError:
        # s0 is not real, so a real rational function can only divide by zero there when the divisor is
        # identically zero (or a nonzero polynomial with the factor |s - s0|^2, which these literals never build).
        with pytest.raises(InvalidArgumentError, match="expression"):
            parse_rational(parser_text)
        return
    num, den = parse_rational(parser_text)
    point, value = complex(s0), complex(reference)
    residual = abs(np.polyval(num, point) - value * np.polyval(den, point))
    bound = np.polyval(np.abs(num), abs(point)) + abs(value) * np.polyval(np.abs(den), abs(point))
    assert residual <= _TOLERANCE * bound, (python_text, parser_text, value)


@pytest.mark.parametrize("text", ["-s**2", "-s^2", "-2**2", "2**3**2", "2^3^2", "s**-2", "-s**-1**2", "1 - -s"])
def test_precedence_of_named_cases_is_pythons(text):
    # The same comparison on the cases the grammar is most likely to get wrong.
    s0 = _Gauss(Fraction(1, 2), Fraction(5, 4))
    reference = complex(_exact(ast.parse(text.replace("^", "**"), mode="eval"), s0))
    num, den = parse_rational(text)
    assert np.polyval(num, complex(s0)) / np.polyval(den, complex(s0)) == pytest.approx(reference, rel=1e-13)
