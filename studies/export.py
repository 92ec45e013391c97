r"""A controller discretised for a real-time loop: the Tustin difference equation, as JSON or a C99 header.

The bilinear (Tustin) substitution s = (2/T)(z - 1)/(z + 1), T = 1/rate
(Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
Sec. 6.3.1), is applied twice, independently:

- to the state space (A, B, C, D) of the controller, giving the discrete
  realisation x[k+1] = Ad x[k] + Bd e[k], u[k] = Cd x[k] + Dd e[k] with
  M = (I - A T/2)^-1, Ad = M (I + A T/2), Bd = M B T, Cd = C M, Dd = D + C M B T/2;
  this is the form the C header's ``step`` runs (well conditioned at any order);
- to the transfer function N(s)/D(s) of degree n, multiplied through by
  (z + 1)^n, giving the difference equation
  u[k] = sum_i b_i e[k-i] - sum_{i>=1} a_i u[k-i] with a_0 = 1, which the
  header's ``step_tf`` runs in transposed direct form II (fine at low order;
  its coefficients lose accuracy as the order grows).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["DiscreteController", "tustin", "c_header"]


@dataclass(frozen=True)
class DiscreteController:
    """A controller discretised by Tustin's rule at ``rate_hz`` (module docstring).

    Attributes
    ----------
    name : str
    rate_hz : float
    A, B, C, D : ndarray
        The discrete state space (shapes n x n, n x 1, 1 x n, 1 x 1).
    b, a : ndarray
        Difference-equation coefficients in powers of z^-1, a[0] = 1.
    """

    name: str
    rate_hz: float
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    b: np.ndarray
    a: np.ndarray

    @property
    def order(self) -> int:
        return int(self.A.shape[0])

    def to_dict(self) -> dict:
        return {"name": self.name, "rate_hz": self.rate_hz, "sample_time_s": 1.0 / self.rate_hz,
                "method": "tustin", "order": self.order, "b": self.b, "a": self.a,
                "A": self.A, "B": self.B, "C": self.C, "D": self.D,
                "difference_equation": "u[k] = sum_i b[i] e[k-i] - sum_{i>=1} a[i] u[k-i]",
                "state_space": "x[k+1] = A x[k] + B e[k], u[k] = C x[k] + D e[k]"}


def _tustin_polynomial(num, den, sample_time: float) -> tuple[np.ndarray, np.ndarray]:
    """N((2/T)(z-1)/(z+1)) (z+1)^n and the same for D, as coefficients of z^-k, normalised to a_0 = 1."""
    n = len(den) - 1
    num = np.concatenate([np.zeros(len(den) - len(num)), np.asarray(num, dtype=float)])
    k = 2.0 / sample_time

    def substitute(poly):
        out = np.zeros(n + 1)
        for i, c in enumerate(poly):  # c s^(n-i) -> c k^(n-i) (z-1)^(n-i) (z+1)^i
            power = n - i
            term = np.array([c * k**power])
            for _ in range(power):
                term = np.polymul(term, [1.0, -1.0])
            for _ in range(i):
                term = np.polymul(term, [1.0, 1.0])
            out = np.polyadd(out, term)
        return out

    b, a = substitute(num), substitute(den)
    return b / a[0], a / a[0]


def tustin(controller, rate_hz: float, *, name: str = "controller") -> DiscreteController:
    """Discretise ``controller`` (continuous SISO, proper) at ``rate_hz`` by Tustin's rule (module docstring).

    Raises
    ------
    InvalidArgumentError
        For a rate that is not a finite number > 0, or a non-SISO controller.
    """
    import control

    from hinfdesign.numerics.polynomials import tf_coefficients

    rate_hz = require_positive("rate", rate_hz)
    sample_time = 1.0 / rate_hz
    if isinstance(controller, control.TransferFunction):
        num, den = tf_coefficients(controller)
        if num.size > den.size:
            raise InvalidArgumentError("controller", f"degree {num.size - 1}/{den.size - 1}",
                                       "a proper controller (an ideal PID has no discrete state space)")
    system = control.ss(controller) if not isinstance(controller, control.StateSpace) else controller
    if system.ninputs != 1 or system.noutputs != 1:
        raise InvalidArgumentError("controller", f"{system.noutputs}x{system.ninputs}", "a SISO controller")
    a_c, b_c, c_c, d_c = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (system.A, system.B, system.C, system.D))
    n = int(system.nstates)
    if n:
        m = np.linalg.inv(np.eye(n) - a_c * (sample_time / 2.0))
        a_d = m @ (np.eye(n) + a_c * (sample_time / 2.0))
        b_d = m @ b_c * sample_time
        d_d = d_c + c_c @ m @ b_c * (sample_time / 2.0)
        c_d = c_c @ m
    else:
        a_d, b_d, c_d, d_d = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), d_c.reshape(1, 1)
    num, den = tf_coefficients(system) if n else (d_c.ravel(), np.array([1.0]))
    b, a = _tustin_polynomial(num, den, sample_time)
    if not (np.all(np.isfinite(a_d)) and np.all(np.isfinite(b))):
        raise InvalidArgumentError("rate", rate_hz, "a rate for which I - A T/2 is invertible (a controller pole "
                                   "at s = 2 rate)")
    return DiscreteController(name=name, rate_hz=float(rate_hz), A=a_d, B=b_d, C=c_d, D=d_d, b=b, a=a)


def _c_number(x: float) -> str:
    if not math.isfinite(x):
        raise InvalidArgumentError("controller", x, "finite discrete coefficients")
    text = repr(float(x))
    return text if any(ch in text for ch in ".en") else text + ".0"


def _c_array(values) -> str:
    return "{" + ", ".join(_c_number(v) for v in np.ravel(values)) + "}"


def c_identifier(name: str) -> str:
    """``name`` made a C identifier prefix (letters, digits and underscores, not starting with a digit)."""
    ident = re.sub(r"[^0-9A-Za-z_]", "_", name) or "controller"
    return ident if not ident[0].isdigit() else "c_" + ident


def c_header(discrete: DiscreteController, *, prefix: str | None = None, source: str = "") -> str:
    """A C99 header running ``discrete``: a state type, ``PREFIX_reset``, ``PREFIX_step`` and ``PREFIX_step_tf``.

    ``PREFIX_step(state, e)`` returns u[k] for the error e[k] by the discrete
    state space; ``PREFIX_step_tf`` by the difference equation (transposed
    direct form II). Both are ``static inline`` and use doubles only.
    """
    p = c_identifier(prefix or discrete.name)
    guard = f"{p.upper()}_TUSTIN_H"
    n, nt = discrete.order, len(discrete.a) - 1
    size, size_tf = max(n, 1), max(nt, 1)
    lines = [
        f"/* {p}: controller discretised by Tustin's rule at {discrete.rate_hz:g} Hz (T = {1 / discrete.rate_hz:g} s),",
        f" * written by jointdesign export{(' from ' + source) if source else ''}.",
        " * u = C(s) e with e = reference - measurement.",
        " *   state space:          x[k+1] = A x[k] + B e[k],  u[k] = C x[k] + D e[k]   (" + p + "_step)",
        " *   difference equation:  u[k] = sum_i b[i] e[k-i] - sum_{i>=1} a[i] u[k-i]  (" + p + "_step_tf)",
        f" * b = {_c_array(discrete.b)}",
        f" * a = {_c_array(discrete.a)}",
        " */",
        f"#ifndef {guard}", f"#define {guard}", "",
        f"#define {p.upper()}_ORDER {n}",
        f"#define {p.upper()}_RATE_HZ {_c_number(discrete.rate_hz)}", "",
        "typedef struct {",
        f"    double x[{size}];   /* state-space state */",
        f"    double w[{size_tf}];   /* difference-equation state (transposed direct form II) */",
        f"}} {p}_state;", "",
        f"static inline void {p}_reset({p}_state *s)",
        "{",
        "    int i;",
        f"    for (i = 0; i < {size}; ++i) s->x[i] = 0.0;",
        f"    for (i = 0; i < {size_tf}; ++i) s->w[i] = 0.0;",
        "}", "",
        f"static inline double {p}_step({p}_state *s, double e)",
        "{",
    ]
    if n:
        lines += [
            f"    static const double A[{n}][{n}] = {{{', '.join(_c_array(row) for row in discrete.A)}}};",
            f"    static const double B[{n}] = {_c_array(discrete.B)};",
            f"    static const double C[{n}] = {_c_array(discrete.C)};",
            f"    const double D = {_c_number(discrete.D[0, 0])};",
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
    else:
        lines += ["    (void)s;", f"    return {_c_number(discrete.D[0, 0])} * e;"]
    lines += ["}", "", f"static inline double {p}_step_tf({p}_state *s, double e)", "{"]
    if nt:
        lines += [
            f"    static const double b[{nt + 1}] = {_c_array(discrete.b)};",
            f"    static const double a[{nt + 1}] = {_c_array(discrete.a)};",
            "    const double u = b[0] * e + s->w[0];",
            "    int i;",
            f"    for (i = 0; i < {nt - 1}; ++i) s->w[i] = b[i + 1] * e - a[i + 1] * u + s->w[i + 1];",
            f"    s->w[{nt - 1}] = b[{nt}] * e - a[{nt}] * u;",
            "    return u;",
        ]
    else:
        lines += ["    (void)s;", f"    return {_c_number(discrete.b[0])} * e;"]
    lines += ["}", "", f"#endif /* {guard} */", ""]
    return "\n".join(lines)
