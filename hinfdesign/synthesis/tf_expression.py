"""A safe parser of transfer-function expressions in s (no ``eval``).

Weights are typed on the command line as rational expressions, e.g.
``"(s/15+1)^3/(s^2*(s/45+1))"``. This module parses them by recursive descent
over the grammar::

    expr    := term (("+" | "-") term)*
    term    := power (("*" | "/" | <implicit>) power)*
    power   := unary (("^" | "**") integer)?
    unary   := ("+" | "-") unary | primary
    primary := number | "s" | "(" expr ")"

Implicit multiplication (``"2s"``, ``"(s+1)(s+2)"``) is accepted. Each node
evaluates to a rational function held as a pair of real polynomials (highest
power first); nothing else can be named or executed. Exact factors ``s`` shared
by numerator and denominator are cancelled; no other cancellation is attempted.
"""

from __future__ import annotations

import re

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = ["parse_tf", "parse_rational"]

_TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|(\*\*|[-+*/^()s]))")
_MAX_LENGTH = 1000
_MAX_EXPONENT = 64

_ALLOWED = "a rational expression in s using numbers, + - * / ^ and parentheses, e.g. '(s/15+1)^3/(s^2*(s/45+1))'"


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens: list[tuple[str, str, int]] = []
        position = 0
        stripped = text.rstrip()
        while position < len(stripped):
            match = _TOKEN.match(stripped, position)
            if match is None:
                self._fail(f"unexpected character {stripped[position].strip() or 'space'!r} at position {position}")
            kind = "num" if match.group(1) is not None else match.group(2)
            self.tokens.append((kind, match.group(1) or match.group(2), match.start(1) if match.group(1) else
                                match.start(2)))
            position = match.end()
        self.index = 0

    def _fail(self, why: str):
        raise InvalidArgumentError("expression", self.text, f"{_ALLOWED} ({why})")

    def _peek(self) -> str | None:
        return self.tokens[self.index][0] if self.index < len(self.tokens) else None

    def _take(self) -> tuple[str, str, int]:
        token = self.tokens[self.index]
        self.index += 1
        return token

    def parse(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.tokens:
            self._fail("empty expression")
        value = self._expr()
        if self._peek() is not None:
            self._fail(f"unexpected {self.tokens[self.index][1]!r} at position {self.tokens[self.index][2]}")
        return value

    def _expr(self):
        value = self._term()
        while self._peek() in ("+", "-"):
            op = self._take()[0]
            other = self._term()
            value = _add(value, other if op == "+" else (-other[0], other[1]))
        return value

    def _term(self):
        value = self._power()
        while self._peek() in ("*", "/", "num", "s", "("):
            op = self._peek()
            if op in ("*", "/"):
                self._take()
            other = self._power()
            if op == "/":
                if not np.any(other[0]):
                    self._fail("division by zero")
                other = (other[1], other[0])
            value = (np.polymul(value[0], other[0]), np.polymul(value[1], other[1]))
        return value

    def _power(self):
        base = self._unary()
        if self._peek() in ("^", "**"):
            self._take()
            sign = 1
            if self._peek() in ("-", "+"):
                sign = -1 if self._take()[0] == "-" else 1
            if self._peek() != "num":
                self._fail("an exponent must be an integer")
            text = self._take()[1]
            if not text.isdigit() or int(text) > _MAX_EXPONENT:
                self._fail(f"exponent {text!r} must be an integer in [-{_MAX_EXPONENT}, {_MAX_EXPONENT}]")
            k = int(text)
            num, den = (np.polynomial.polynomial.polypow(p[::-1], k)[::-1] for p in base)
            if sign < 0:
                if not np.any(num):
                    self._fail("zero raised to a negative power")
                num, den = den, num
            base = (num, den)
        return base

    def _unary(self):
        if self._peek() in ("+", "-"):
            op = self._take()[0]
            num, den = self._unary()
            return (-num if op == "-" else num, den)
        return self._primary()

    def _primary(self):
        kind = self._peek()
        if kind is None:
            self._fail("unexpected end of expression")
        token = self._take()
        if kind == "num":
            return np.array([float(token[1])]), np.array([1.0])
        if kind == "s":
            return np.array([1.0, 0.0]), np.array([1.0])
        if kind == "(":
            value = self._expr()
            if self._peek() != ")":
                self._fail(f"missing ')' for '(' at position {token[2]}")
            self._take()
            return value
        self._fail(f"unexpected {token[1]!r} at position {token[2]}")


def _add(a, b):
    if a[1].shape == b[1].shape and np.array_equal(a[1], b[1]):
        return np.polyadd(a[0], b[0]), a[1]
    return np.polyadd(np.polymul(a[0], b[1]), np.polymul(b[0], a[1])), np.polymul(a[1], b[1])


def _trim(poly: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(poly)
    return poly[nz[0]:] if nz.size else np.zeros(1)


def parse_rational(expression: str) -> tuple[np.ndarray, np.ndarray]:
    """Parse ``expression`` into (numerator, denominator) coefficients, highest power first.

    The denominator is normalised to a unit leading coefficient and exact
    common factors ``s`` are cancelled.

    Raises
    ------
    InvalidArgumentError
        If the text is not a rational expression in s, or its denominator is zero.

    Examples
    --------
    >>> num, den = parse_rational("(s+1)/(s^2*(s/2+1))")
    >>> num.tolist(), den.tolist()
    ([2.0, 2.0], [1.0, 2.0, 0.0, 0.0])
    """
    if not isinstance(expression, str) or len(expression) > _MAX_LENGTH:
        raise InvalidArgumentError("expression", expression, f"a string of at most {_MAX_LENGTH} characters")
    num, den = _Parser(expression).parse()
    num, den = _trim(np.asarray(num, dtype=float)), _trim(np.asarray(den, dtype=float))
    if not np.any(den):
        raise InvalidArgumentError("expression", expression, f"{_ALLOWED} (the denominator is identically zero)")
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    if not np.all(np.isfinite(num)) or not np.all(np.isfinite(den)):
        raise InvalidArgumentError("expression", expression, f"{_ALLOWED} (coefficients overflow)")
    lead = den[0]
    return num / lead, den / lead


def parse_tf(expression: str) -> control.TransferFunction:
    """Parse ``expression`` (a rational function of s) into a ``control.TransferFunction``.

    Examples
    --------
    >>> parse_tf("(s/15+1)^3/(s^2*(s/45+1))").den[0][0].tolist()[-2:]
    [0.0, 0.0]
    """
    num, den = parse_rational(expression)
    return control.tf(num, den)
