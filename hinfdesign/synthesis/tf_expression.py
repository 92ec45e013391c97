"""A safe parser of transfer-function expressions in s (no ``eval``).

Weights are typed on the command line as rational expressions, e.g.
``"(s/15+1)^3/(s^2*(s/45+1))"``. This module parses them by recursive descent
over Python's own arithmetic grammar (the Python Language Reference, section
"Expressions": the power operator binds tighter than a unary minus on its left
and is right-associative, so ``-s**2 == -(s**2)`` and ``2**3**2 == 2**9``)::

    expr    := term (("+" | "-") term)*
    term    := factor (("*" | "/" | <implicit>) factor)*
    factor  := ("+" | "-") factor | power
    power   := primary (("^" | "**") factor)?
    primary := number | "s" | "(" expr ")"

``^`` and ``**`` both mean power; an exponent must be a constant integer of at
most ``MAX_EXPONENT`` in magnitude, and a number must be one literal
(``"1.2.3"`` is refused).

Implicit multiplication (``<implicit>`` above) is the one convenience beyond
python-control's and MATLAB's syntax, which accept none: a number, ``s`` or a
closing parenthesis written directly (no space) before ``s`` or ``(`` multiplies
it, as in a textbook, so ``"2s"`` is 2*s, ``"10(s+1)^2"`` is 10*(s+1)^2 and
``"s(s+2)"``, ``"(s+1)(s+2)"`` are products. It binds exactly like ``*``, which
makes it ambiguous after a ``/`` of the same term: ``"1/2s"`` reads as 1/(2 s)
to a person and as s/2 to Python, so it is refused with both spellings
(``"1/(2*s)"``, ``"1/2*s"``) in the message, as is ``"1/(s+1)(s+2)"``. Every
other juxtaposition is refused with its position, since no reading of it is
safe to guess: across a space (``"s 2"``, ``"2 s"``), a number after ``s`` or
``)`` (``"s2"``, ``"(s+1)2"``), ``"ss"`` and two numbers (``"1 2"``).

Nesting is bounded by ``MAX_DEPTH`` and the text by ``MAX_LENGTH`` characters.
Each node evaluates to a rational function held as a pair of real polynomials
(highest power first); nothing else can be named or executed. Exact factors ``s`` shared by numerator
and denominator are cancelled; no other cancellation is attempted.
"""

from __future__ import annotations

import math
import re

import numpy as np

from typing import TYPE_CHECKING

from hinfdesign.errors import InvalidArgumentError

if TYPE_CHECKING:
    import control

__all__ = ["parse_tf", "parse_rational", "MAX_LENGTH", "MAX_DEPTH", "MAX_EXPONENT"]

_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_TOKEN = re.compile(rf"\s*(?:({_NUMBER})|(\*\*|[-+*/^()s]))")
MAX_LENGTH = 1000
MAX_DEPTH = 100
MAX_EXPONENT = 64
# A literal must be 0 or of a magnitude whose products with others stay normal floats.
_LITERAL_RANGE = (1e-100, 1e100)

_ALLOWED = "a rational expression in s using numbers, + - * / ^ and parentheses, e.g. '(s/15+1)^3/(s^2*(s/45+1))'"


class _Parser:
    def __init__(self, text: str, name: str):
        self.text = text
        self.name = name
        self.depth = 0
        self.tokens: list[tuple[str, str, int]] = []
        position = 0
        stripped = text.rstrip()
        while position < len(stripped):
            match = _TOKEN.match(stripped, position)
            if match is None:
                self._fail(f"unexpected character {stripped[position].strip() or 'space'!r} at position {position}")
            if match.group(1) is not None:
                if match.end() < len(stripped) and (stripped[match.end()] in ".eE" or stripped[match.end()].isdigit()):
                    self._fail(f"malformed number at position {match.start(1)}")
                self.tokens.append(("num", match.group(1), match.start(1)))
            else:
                self.tokens.append((match.group(2), match.group(2), match.start(2)))
            position = match.end()
        self.index = 0

    def _fail(self, why: str):
        raise InvalidArgumentError(self.name, self.text, f"{_ALLOWED} ({why})")

    def _peek(self) -> str | None:
        return self.tokens[self.index][0] if self.index < len(self.tokens) else None

    def _take(self) -> tuple[str, str, int]:
        token = self.tokens[self.index]
        self.index += 1
        return token

    def _enter(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            self._fail(f"nested more than {MAX_DEPTH} levels deep")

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
        first = self.index
        value = self._factor()
        left = first  # the first token of the factor just parsed
        divided = False
        while self._peek() in ("*", "/", "num", "s", "("):
            op = self._peek()
            if op in ("*", "/"):
                self._take()
                divided = divided or op == "/"
            else:
                self._check_implicit(first, left, divided)
            left = self.index
            other = self._factor()
            if op == "/":
                if not np.any(other[0]):
                    self._fail("division by zero")
                other = (other[1], other[0])
            value = (np.polymul(value[0], other[0]), np.polymul(value[1], other[1]))
        return value

    def _span(self, first: int, last: int) -> str:
        """The text of tokens ``first`` to ``last`` inclusive, as typed."""
        return self.text[self.tokens[first][2]:self.tokens[last][2] + len(self.tokens[last][1])]

    def _check_implicit(self, first: int, left: int, divided: bool) -> None:
        """Refuse a juxtaposition that the module docstring does not define as a product.

        ``first`` and ``left`` are the indices of the first tokens of the term and of the factor
        before the juxtaposition; the refusals quote the expression's own text.
        """
        left_kind, left_text, left_start = self.tokens[self.index - 1]
        right_kind, right_text, position = self.tokens[self.index]
        if left_kind == "num" and right_kind == "num":
            self._fail(f"two numbers in a row at position {position}")
        save = self.index, self.depth
        self._factor()  # parsed only to quote the factor on the right
        right = self._span(save[0], self.index - 1)
        self.index, self.depth = save
        factor = self._span(left, save[0] - 1)
        adjacent = left_start + len(left_text) == position
        if not adjacent or right_kind not in ("s", "(") or (left_kind, right_kind) == ("s", "s"):
            self._fail(f"missing '*' between {left_text!r} and {right_text!r} at position {position}: "
                       f"write '{factor}*{right}'")
        if divided:
            quotient = self._span(first, left - 1)
            self._fail(f"'{factor}{right}' after '/' at position {self.tokens[left][2]} is ambiguous: write "
                       f"'{quotient}({factor}*{right})' to divide by the product, or '{quotient}{factor}*{right}' "
                       f"to multiply the quotient")

    def _factor(self):
        if self._peek() in ("+", "-"):
            self._enter()
            op = self._take()[0]
            num, den = self._factor()
            self.depth -= 1
            return (-num if op == "-" else num, den)
        return self._power()

    def _power(self):
        base = self._primary()
        if self._peek() not in ("^", "**"):
            return base
        position = self._take()[2]
        self._enter()
        exponent = self._factor()
        self.depth -= 1
        k = _constant(exponent)
        if k is None or k != round(k) or abs(k) > MAX_EXPONENT:
            self._fail(f"the exponent at position {position} must be a constant integer in "
                       f"[-{MAX_EXPONENT}, {MAX_EXPONENT}]")
        k = int(round(k))
        num, den = (np.polynomial.polynomial.polypow(p[::-1], abs(k))[::-1] for p in base)
        if k < 0:
            if not np.any(num):
                self._fail("zero raised to a negative power")
            num, den = den, num
        return num, den

    def _primary(self):
        kind = self._peek()
        if kind is None:
            self._fail("unexpected end of expression")
        token = self._take()
        if kind == "num":
            value = float(token[1])
            if value != 0.0 and not _LITERAL_RANGE[0] <= value <= _LITERAL_RANGE[1]:
                self._fail(f"the number {token[1]!r} at position {token[2]} must be 0 or of a magnitude in "
                           f"[{_LITERAL_RANGE[0]:g}, {_LITERAL_RANGE[1]:g}]")
            return np.array([value]), np.array([1.0])
        if kind == "s":
            return np.array([1.0, 0.0]), np.array([1.0])
        if kind == "(":
            self._enter()
            value = self._expr()
            if self._peek() != ")":
                self._fail(f"missing ')' for '(' at position {token[2]}")
            self._take()
            self.depth -= 1
            return value
        self._fail(f"unexpected {token[1]!r} at position {token[2]}")


def _constant(value) -> float | None:
    """The value of a rational function that does not depend on s, else None."""
    num, den = _trim(np.asarray(value[0], dtype=float)), _trim(np.asarray(value[1], dtype=float))
    if num.size == 1 and den.size == 1 and den[0] != 0.0:
        out = num[0] / den[0]
        return float(out) if math.isfinite(out) else None
    return None


def _add(a, b):
    if a[1].shape == b[1].shape and np.array_equal(a[1], b[1]):
        return np.polyadd(a[0], b[0]), a[1]
    return np.polyadd(np.polymul(a[0], b[1]), np.polymul(b[0], a[1])), np.polymul(a[1], b[1])


def _trim(poly: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(poly)
    return poly[nz[0]:] if nz.size else np.zeros(1)


def parse_rational(expression: str, *, name: str = "expression") -> tuple[np.ndarray, np.ndarray]:
    """Parse ``expression`` into (numerator, denominator) coefficients, highest power first.

    The denominator is normalised to a unit leading coefficient and exact
    common factors ``s`` are cancelled.

    Parameters
    ----------
    expression : str
        The rational function of s (grammar in the module docstring).
    name : str, optional
        How the caller names the expression (an argument or a command-line flag such as ``"--w2"``); error
        messages use it.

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
    if not isinstance(expression, str) or len(expression) > MAX_LENGTH:
        raise InvalidArgumentError(name, expression, f"a string of at most {MAX_LENGTH} characters")
    with np.errstate(all="ignore"):  # overflow is reported below as an error, not as a warning
        num, den = _Parser(expression, name).parse()
    num, den = _trim(np.asarray(num, dtype=float)), _trim(np.asarray(den, dtype=float))
    if not np.any(den):
        raise InvalidArgumentError(name, expression, f"{_ALLOWED} (the denominator is identically zero)")
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    if not np.all(np.isfinite(num)) or not np.all(np.isfinite(den)):
        raise InvalidArgumentError(name, expression, f"{_ALLOWED} (coefficients overflow)")
    lead = den[0]
    return num / lead, den / lead


def parse_tf(expression: str, *, name: str = "expression") -> "control.TransferFunction":
    """Parse ``expression`` (a rational function of s) into a ``control.TransferFunction``.

    ``name`` is how the caller names the expression in error messages (see :func:`parse_rational`).

    Examples
    --------
    >>> parse_tf("(s/15+1)^3/(s^2*(s/45+1))").den[0][0].tolist()[-2:]
    [0.0, 0.0]
    """
    num, den = parse_rational(expression, name=name)
    import control  # here, not at import: the command line checks expressions before loading python-control

    return control.tf(num, den)
