"""A discretised controller as a C99 header, with every user-supplied text escaped on its way into C.

The only text of the user's that reaches the header (the design's name, the
file it came from, its expressions, notes) passes through :func:`c_comment_text`
and lands inside one block comment; identifiers come from :func:`c_identifier`
(ASCII letters, digits and underscores only). The header runs the controller
three ways, all ``static inline`` in doubles: ``PREFIX_step`` (the discrete
state space), ``PREFIX_step_sos`` (the cascade of second-order sections, each
in transposed direct form II as scipy.signal's ``sosfilt``) and, up to order
2 only, ``PREFIX_step_tf`` (the direct difference equation).
"""

from __future__ import annotations

import math
import re

import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = ["c_comment_text", "c_identifier", "c_header"]

_PLAIN = frozenset(chr(code) for code in range(0x20, 0x7F)) - {"\\"}


def c_comment_text(text: str) -> str:
    r"""``text`` as printable ASCII that cannot end, nest or splice a C block comment, nor form a trigraph.

    Escaped as ``\xNN`` (``\uNNNN``, ``\UNNNNNNNN`` above 0xFF): every character
    outside 0x20-0x7E (newlines, NUL, bytes decoded as surrogates), every
    backslash (so no backslash-newline splice, C99 5.1.1.2 phase 2), a ``*``
    or ``/`` next to the other (no ``*/`` closing the comment, no ``/*`` that
    ``-Wcomment`` reports) and a ``?`` next to another (no ``??/`` trigraph,
    C99 5.2.1.1), a neighbour beyond either end counting as ``/`` and ``?``. The escapes
    contain none of these, so the result is safe next to any text but a ``*``.
    """
    text = str(text)
    out = []
    for i, ch in enumerate(text):
        # Beyond either end the neighbour is unknown: taken to be "/" and "?" (a "*" or "?" at an end is escaped).
        neighbours = set(text[i - 1] if i else "/?") | set(text[i + 1] if i + 1 < len(text) else "/?")
        risky = ((ch == "*" and "/" in neighbours) or (ch == "/" and "*" in neighbours)
                 or (ch == "?" and "?" in neighbours))
        if ch in _PLAIN and not risky:
            out.append(ch)
        else:
            code = ord(ch)
            out.append(f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}")
    return "".join(out)


def c_identifier(name: str) -> str:
    """``name`` made a C identifier prefix (ASCII letters, digits and underscores, not starting with a digit)."""
    ident = re.sub(r"[^0-9A-Za-z_]", "_", str(name)) or "controller"
    return ident if not ident[0].isdigit() else "c_" + ident


def _c_number(x: float) -> str:
    if not math.isfinite(x):
        raise InvalidArgumentError("controller", x, "finite discrete coefficients")
    text = repr(float(x))
    return text if any(ch in text for ch in ".en") else text + ".0"


def _c_array(values) -> str:
    return "{" + ", ".join(_c_number(v) for v in np.ravel(values)) + "}"


def _state_space_step(p: str, d) -> list[str]:
    n = d.order
    if not n:
        return ["    (void)s;", f"    return {_c_number(d.D[0, 0])} * e;"]
    return [
        f"    static const double A[{n}][{n}] = {{{', '.join(_c_array(row) for row in d.A)}}};",
        f"    static const double B[{n}] = {_c_array(d.B)};",
        f"    static const double C[{n}] = {_c_array(d.C)};",
        f"    const double D = {_c_number(d.D[0, 0])};",
        f"    double next[{n}];",
        "    double u = D * e;",
        "    int i, j;",
        f"    for (i = 0; i < {n}; ++i) u += C[i] * s->x[i];",
        f"    for (i = 0; i < {n}; ++i) {{",
        "        next[i] = B[i] * e;",
        f"        for (j = 0; j < {n}; ++j) next[i] += A[i][j] * s->x[j];",
        "    }",
        f"    for (i = 0; i < {n}; ++i) s->x[i] = next[i];",
        "    return u;",
    ]


def _sections_step(d) -> list[str]:
    m = len(d.sos)
    return [
        f"    static const double S[{m}][6] = {{{', '.join(_c_array(row) for row in d.sos)}}};",
        "    double v = e;",
        "    int i;",
        f"    for (i = 0; i < {m}; ++i) {{",
        "        const double y = S[i][0] * v + s->z[i][0];",
        "        s->z[i][0] = S[i][1] * v - S[i][4] * y + s->z[i][1];",
        "        s->z[i][1] = S[i][2] * v - S[i][5] * y;",
        "        v = y;",
        "    }",
        "    return v;",
    ]


def _difference_equation_step(d) -> list[str]:
    nt = len(d.a) - 1
    if not nt:
        return ["    (void)s;", f"    return {_c_number(d.b[0])} * e;"]
    return [
        f"    static const double b[{nt + 1}] = {_c_array(d.b)};",
        f"    static const double a[{nt + 1}] = {_c_array(d.a)};",
        "    const double u = b[0] * e + s->w[0];",
        *([f"    s->w[0] = b[1] * e - a[1] * u + s->w[1];"] if nt == 2 else []),
        f"    s->w[{nt - 1}] = b[{nt}] * e - a[{nt}] * u;",
        "    return u;",
    ]


def c_header(discrete, *, prefix: str | None = None, source: str = "", notes=()) -> str:
    """A C99 header running ``discrete`` (a :class:`~studies.export.DiscreteController`; module docstring).

    ``source`` (the design file) and each of ``notes`` go into the opening comment
    through :func:`c_comment_text`; ``prefix`` (default: the controller's name)
    through :func:`c_identifier`.
    """
    p = c_identifier(prefix or discrete.name)
    guard = f"{p.upper()}_TUSTIN_H"
    n, m = discrete.order, len(discrete.sos)
    direct = discrete.b is not None
    warp = f", prewarped at {discrete.prewarp_hz:g} Hz" if discrete.prewarp_hz is not None else ""
    comment = [f"{p}: controller of order {n} discretised by Tustin's rule at {discrete.rate_hz:g} Hz "
               f"(T = {1 / discrete.rate_hz:g} s{warp}),",
               f"written by jointdesign export from design {c_comment_text(discrete.name)}"
               + (f" ({c_comment_text(source)})." if source else "."),
               *(c_comment_text(note) for note in notes),
               "u = C(s) e with e = reference - measurement; call one step function per sample.",
               f"  {p}_step:     x[k+1] = A x[k] + B e[k], u[k] = C x[k] + D e[k]",
               f"  {p}_step_sos: {m} second-order sections in cascade, each (transposed direct form II)",
               "               y[k] = b0 v[k] + b1 v[k-1] + b2 v[k-2] - a1 y[k-1] - a2 y[k-2]"]
    if direct:
        comment.append(f"  {p}_step_tf:  u[k] = sum_i b[i] e[k-i] - sum_(i>=1) a[i] u[k-i]")
    else:
        comment.append(f"  (no direct difference equation: at order {n} > 2 its coefficients are ill-conditioned)")
    lines = ["/* " + comment[0], *(" * " + line for line in comment[1:]), " */",
             f"#ifndef {guard}", f"#define {guard}", "",
             f"#define {p.upper()}_ORDER {n}",
             f"#define {p.upper()}_SECTIONS {m}",
             f"#define {p.upper()}_RATE_HZ {_c_number(discrete.rate_hz)}", "",
             "typedef struct {",
             f"    double x[{max(n, 1)}];     /* state-space state */",
             f"    double z[{m}][2];  /* second-order sections' states */"]
    if direct:
        lines.append(f"    double w[{max(n, 1)}];     /* difference-equation state (transposed direct form II) */")
    lines += [f"}} {p}_state;", "",
              f"static inline void {p}_reset({p}_state *s)", "{", "    int i;",
              f"    for (i = 0; i < {max(n, 1)}; ++i) s->x[i] = 0.0;",
              f"    for (i = 0; i < {m}; ++i) s->z[i][0] = s->z[i][1] = 0.0;"]
    if direct:
        lines.append(f"    for (i = 0; i < {max(n, 1)}; ++i) s->w[i] = 0.0;")
    lines += ["}", "", f"static inline double {p}_step({p}_state *s, double e)", "{",
              *_state_space_step(p, discrete), "}", "",
              f"static inline double {p}_step_sos({p}_state *s, double e)", "{", *_sections_step(discrete), "}", ""]
    if direct:
        lines += [f"static inline double {p}_step_tf({p}_state *s, double e)", "{",
                  *_difference_equation_step(discrete), "}", ""]
    lines += [f"#endif /* {guard} */", ""]
    return "\n".join(lines)
