r"""A controller discretised for a real-time loop by Tustin's rule: state space and second-order sections.

The bilinear (Tustin) substitution s = c (z - 1)/(z + 1), with c = 2/T for a
sample time T = 1/rate, or c = w/tan(w T/2) when the frequency w is pinned
(prewarping; Franklin, Powell and Workman, *Digital Control of Dynamic
Systems*, 3rd ed., Sec. 6.3.1-6.3.2), is applied to a balanced state space
(A, B, C, D) of the controller: with h = 2/c and M = (I - A h/2)^-1,

    Ad = M (I + A h/2),  Bd = M B h,  Cd = C M,  Dd = D + C M B h/2,

the realisation the C header's ``step`` runs (well conditioned at any order).
The same discrete system is also given as a cascade of second-order sections
in scipy.signal's ``sos`` convention (rows [b0 b1 b2 1 a1 a2], the gain in
the first), built by :func:`scipy.signal.zpk2sos` from the eigenvalues of Ad
and the transmission zeros of (Ad, Bd, Cd, Dd) (a generalised eigenvalue
problem on the Rosenbrock pencil, never a high-order polynomial). A direct
difference equation u[k] = sum_i b_i e[k-i] - sum_{i>=1} a_i u[k-i] is
given only up to order 2, where it is that single section.

Before any matrix is inverted the rate is checked: a controller pole beyond
the Nyquist frequency (|s| >= pi rate) or at the map's singular point s = c is
refused with the numbers. :func:`tustin_shifts` reports how far the map moves
each pole and zero, comparing s with the continuous equivalent log(z)/T of its
image z (the exact sampled image of s is exp(s T)). :func:`sampled_loop` closes
the discrete controller around the plant held by a zero-order hold (exact
for a D/A converter, Franklin et al. Sec. 6.2) and reports its poles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["DiscreteController", "TustinShift", "SampledLoop", "tustin", "tustin_shifts", "sampled_loop",
           "DIRECT_FORM_MAX_ORDER"]

#: The highest order for which the direct difference equation is emitted (one second-order section).
DIRECT_FORM_MAX_ORDER = 2

# A generalised eigenvalue above this many times the pencil's norm is an infinite zero (QZ returns those with
# beta ~ 1e-16 relative); a finite zero so large changes the response on |z| <= 1 by less than 1e-12 relative.
_INFINITE_ZERO = 1e12


@dataclass(frozen=True)
class DiscreteController:
    """A controller discretised by Tustin's rule at ``rate_hz`` (module docstring).

    Attributes
    ----------
    name : str
    rate_hz : float
    prewarp_hz : float or None
        The frequency the map keeps exact, if one was pinned.
    A, B, C, D : ndarray
        The discrete state space (shapes n x n, n x 1, 1 x n, 1 x 1).
    sos : ndarray
        Second-order sections, one row [b0, b1, b2, 1, a1, a2] each (scipy.signal convention).
    b, a : ndarray or None
        Direct difference-equation coefficients in powers of z^-1 (a[0] = 1), for order <= 2 only.
    """

    name: str
    rate_hz: float
    prewarp_hz: float | None
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    sos: np.ndarray
    b: np.ndarray | None
    a: np.ndarray | None

    @property
    def order(self) -> int:
        return int(self.A.shape[0])

    def __repr__(self) -> str:
        return (f"DiscreteController({self.name!r}, order {self.order}, {len(self.sos)} sections, "
                f"Tustin at {self.rate_hz:g} Hz)")

    def to_dict(self) -> dict:
        record = {"name": self.name, "rate_hz": self.rate_hz, "sample_time_s": 1.0 / self.rate_hz,
                  "method": "tustin", "prewarp_hz": self.prewarp_hz, "order": self.order,
                  "A": self.A, "B": self.B, "C": self.C, "D": self.D,
                  "state_space": "x[k+1] = A x[k] + B e[k], u[k] = C x[k] + D e[k]",
                  "sos": self.sos,
                  "second_order_sections": "cascade of rows [b0, b1, b2, 1, a1, a2], each "
                                           "y[k] = b0 v[k] + b1 v[k-1] + b2 v[k-2] - a1 y[k-1] - a2 y[k-2]"}
        if self.b is not None:
            record.update({"b": self.b, "a": self.a,
                           "difference_equation": "u[k] = sum_i b[i] e[k-i] - sum_{i>=1} a[i] u[k-i]"})
        return record


@dataclass(frozen=True)
class TustinShift:
    """How far Tustin's rule moves one pole or zero: ``s`` (rad/s) against the continuous equivalent of its image.

    Attributes
    ----------
    kind : str
        "pole" or "zero".
    s : complex
        The continuous pole or zero.
    equivalent : complex
        log(z)/T for its image z = (c + s)/(c - s); inf when z is infinite.
    """

    kind: str
    s: complex
    equivalent: complex

    @property
    def relative(self) -> float:
        """|equivalent - s| / |s| (0 for s = 0, which maps to z = 1 exactly)."""
        if self.s == 0:
            return 0.0
        return float(abs(self.equivalent - self.s) / abs(self.s))

    def __str__(self) -> str:
        return f"{self.kind} {_rad_s(self.s)} rad/s to {_rad_s(self.equivalent)} ({100 * self.relative:.3g} %)"

    def __repr__(self) -> str:
        return f"TustinShift({self})"


def _rad_s(s: complex) -> str:
    s = complex(s)
    if not math.isfinite(abs(s)):
        return "inf"
    return f"{s.real:.4g}" if abs(s.imag) <= 1e-12 * abs(s) else f"{s.real:.4g}{s.imag:+.4g}j"


def _state_space(controller):
    """(A, B, C, D) of a proper SISO controller, diagonally scaled (scipy's ``matrix_balance``)."""
    import control
    from scipy.linalg import matrix_balance

    from hinfdesign.numerics.polynomials import tf_coefficients

    if isinstance(controller, control.TransferFunction):
        num, den = tf_coefficients(controller)
        if num.size > den.size:
            raise InvalidArgumentError("controller", f"degree {num.size - 1}/{den.size - 1}",
                                       "a proper controller (an ideal PID has no discrete state space)")
    if not isinstance(controller, (control.StateSpace, control.TransferFunction)):
        raise InvalidArgumentError("controller", controller, "a control.StateSpace or control.TransferFunction")
    system = controller if isinstance(controller, control.StateSpace) else control.ss(controller)
    if system.ninputs != 1 or system.noutputs != 1:
        raise InvalidArgumentError("controller", f"{system.noutputs}x{system.ninputs}", "a SISO controller")
    a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (system.A, system.B, system.C, system.D))
    n = int(system.nstates)
    a, b, c = a.reshape(n, n), b.reshape(n, 1), c.reshape(1, n)
    if not all(np.all(np.isfinite(m)) for m in (a, b, c, d)):
        raise InvalidArgumentError("controller", "non-finite matrices", "a controller with finite A, B, C, D")
    if n:
        # Balance the system matrix [[A, B], [C, 0]] (as MATLAB's ssbal), the input and output left unscaled:
        # balancing A alone lets a state that B and C barely reach take an arbitrary scale.
        _, (scale, _) = matrix_balance(np.block([[a, b], [c, np.zeros((1, 1))]]), permute=False, separate=True)
        scale = scale[:n] / scale[n]
        a, b, c = a * scale[None, :] / scale[:, None], b / scale[:, None], c * scale[None, :]
    return a, b, c, d.reshape(1, 1)


def _map_constant(rate_hz: float, prewarp_hz: float | None) -> float:
    """c of s = c (z - 1)/(z + 1): 2 rate, or w/tan(w T/2) with w = 2 pi prewarp_hz."""
    if prewarp_hz is None:
        return 2.0 * rate_hz
    prewarp_hz = require_positive("prewarp", prewarp_hz)
    if prewarp_hz >= rate_hz / 2.0:
        raise InvalidArgumentError("prewarp", prewarp_hz, f"a frequency below the Nyquist frequency "
                                                          f"{rate_hz / 2:g} Hz of the rate {rate_hz:g} Hz")
    w = 2.0 * math.pi * prewarp_hz
    return w / math.tan(w / (2.0 * rate_hz))


def _check_poles(poles: np.ndarray, rate_hz: float, c: float) -> None:
    """Refuse poles beyond the Nyquist frequency or at the map's singular point, before any inversion."""
    nyquist = math.pi * rate_hz
    if poles.size:
        fastest = poles[np.argmax(np.abs(poles))]
        if abs(fastest) >= nyquist:
            raise InvalidArgumentError("rate", rate_hz, f"a rate whose Nyquist frequency pi rate = {nyquist:.4g} rad/s "
                                                        f"is above every controller pole (a pole at "
                                                        f"{_rad_s(fastest)} rad/s, |s| = {abs(fastest):.4g}; "
                                                        f"rate > {abs(fastest) / math.pi:.4g} Hz)")
        nearest = poles[np.argmin(np.abs(poles - c))]
        if abs(nearest - c) <= 1e-6 * c:
            raise InvalidArgumentError("rate", rate_hz, f"a rate whose Tustin map s = {c:.6g} (z - 1)/(z + 1) has "
                                                        f"no controller pole at its singular point s = {c:.6g} "
                                                        f"rad/s (the pole {_rad_s(nearest)} rad/s maps to "
                                                        f"z = infinity)")


def _transmission_zeros(a, b, c, d) -> np.ndarray:
    """Finite zeros of a SISO (A, B, C, D): eigenvalues of the pencil [[A, B], [C, D]] - z [[I, 0], [0, 0]]."""
    from scipy.linalg import eigvals

    n = a.shape[0]
    if n == 0:
        return np.zeros(0)
    pencil = np.block([[a, b], [c, d]])
    mass = np.zeros((n + 1, n + 1))
    mass[:n, :n] = np.eye(n)
    alpha, beta = eigvals(pencil, mass, homogeneous_eigvals=True)
    # An infinite zero comes out of QZ with beta at round-off level, not always exactly 0.
    finite = np.abs(alpha) < _INFINITE_ZERO * max(1.0, np.linalg.norm(pencil, 1)) * np.abs(beta)
    return alpha[finite] / beta[finite]


def _evaluation_point(roots: np.ndarray) -> complex:
    """A point on the unit circle as far as possible from every pole and zero (where the gain is matched)."""
    points = np.exp(1j * np.linspace(0.0, math.pi, 97))
    if roots.size == 0:
        return complex(points[0])
    distance = np.min(np.abs(points[:, None] - roots[None, :]), axis=1)
    return complex(points[np.argmax(distance)])


def _second_order_sections(a, b, c, d) -> np.ndarray:
    """The discrete (A, B, C, D) as scipy.signal sections, from its poles, zeros and gain (module docstring)."""
    from scipy.signal import zpk2sos

    n = a.shape[0]
    poles = np.linalg.eigvals(a) if n else np.zeros(0)
    zeros = _transmission_zeros(a, b, c, d)
    z0 = _evaluation_point(np.concatenate([poles, zeros]))
    value = complex((c @ np.linalg.solve(z0 * np.eye(n) - a, b) + d)[0, 0]) if n else complex(d[0, 0])
    gain = (value * np.prod(z0 - poles) / np.prod(z0 - zeros)).real
    sos = zpk2sos(zeros, poles, gain) if n else np.array([[gain, 0.0, 0.0, 1.0, 0.0, 0.0]])
    # zpk2sos completes missing zeros with zeros at z = 0 (an advance by one sample each); a delay is meant:
    # move each of those numerators one power of z^-1 down (its last coefficient is the one zero at z = 0).
    for _ in range(poles.size - zeros.size):
        row = next(i for i in range(len(sos)) if sos[i, 2] == 0.0 and np.any(sos[i, :3]))
        sos[row, :3] = [0.0, sos[row, 0], sos[row, 1]]
    return np.asarray(sos, dtype=float)


def tustin(controller, rate_hz: float, *, prewarp_hz: float | None = None,
           name: str = "controller") -> DiscreteController:
    """Discretise ``controller`` (continuous SISO, proper) at ``rate_hz`` by Tustin's rule (module docstring).

    Parameters
    ----------
    controller : control.StateSpace or control.TransferFunction
    rate_hz : float
        The loop's sample rate.
    prewarp_hz : float, optional
        A frequency below Nyquist that the map keeps exact.
    name : str

    Raises
    ------
    InvalidArgumentError
        For a rate that is not a finite number > 0, a controller pole beyond the Nyquist frequency
        or at s = c, a prewarp frequency not in (0, rate/2), or a non-SISO or improper controller.
    """
    rate_hz = require_positive("rate", rate_hz)
    c_map = _map_constant(rate_hz, prewarp_hz)
    a_c, b_c, c_c, d_c = _state_space(controller)
    n = a_c.shape[0]
    _check_poles(np.linalg.eigvals(a_c) if n else np.zeros(0), rate_hz, c_map)
    if n:
        from scipy.linalg import lu_factor, lu_solve

        h = 2.0 / c_map
        lu = lu_factor(np.eye(n) - a_c * (h / 2.0))
        a_d = lu_solve(lu, np.eye(n) + a_c * (h / 2.0))
        m_b = lu_solve(lu, b_c)
        b_d = m_b * h
        c_d = lu_solve(lu, c_c.T, trans=1).T
        d_d = d_c + c_c @ m_b * (h / 2.0)
    else:
        a_d, b_d, c_d, d_d = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), d_c
    if not all(np.all(np.isfinite(m)) for m in (a_d, b_d, c_d, d_d)):
        raise InvalidArgumentError("rate", rate_hz, "a rate at which the discrete controller is finite")
    sos = _second_order_sections(a_d, b_d, c_d, d_d)
    b = a = None
    if n <= DIRECT_FORM_MAX_ORDER:
        b, a = sos[0, :n + 1].copy(), sos[0, 3:4 + n].copy()
    return DiscreteController(name=name, rate_hz=float(rate_hz),
                              prewarp_hz=None if prewarp_hz is None else float(prewarp_hz),
                              A=a_d, B=b_d, C=c_d, D=d_d, sos=sos, b=b, a=a)


def tustin_shifts(controller, rate_hz: float, *, prewarp_hz: float | None = None) -> tuple[TustinShift, ...]:
    """Each finite pole and zero of ``controller`` and the continuous equivalent log(z)/T of its Tustin image z.

    The sampled image of s is exp(s T) (the matched pole-zero map); Tustin's rule
    sends s to z = (c + s)/(c - s) instead, whose equivalent log(z)/T differs from
    s by the frequency warping (Franklin, Powell and Workman, Sec. 6.3.2).
    """
    rate_hz = require_positive("rate", rate_hz)
    c_map = _map_constant(rate_hz, prewarp_hz)
    a, b, c, d = _state_space(controller)
    poles = np.linalg.eigvals(a) if a.shape[0] else np.zeros(0)
    shifts = []
    for kind, roots in (("pole", poles), ("zero", _transmission_zeros(a, b, c, d))):
        for s in roots:
            with np.errstate(divide="ignore", invalid="ignore"):
                z = (c_map + s) / (c_map - s)
                equivalent = np.log(complex(z)) * rate_hz if np.isfinite(z) and z != 0 else complex(math.inf)
            shifts.append(TustinShift(kind=kind, s=complex(s), equivalent=complex(equivalent)))
    return tuple(shifts)


@dataclass(frozen=True)
class SampledLoop:
    """The sampled closed loop: ZOH plant with a :class:`DiscreteController` in negative feedback.

    Attributes
    ----------
    rate_hz : float
    poles : ndarray
        Closed-loop poles (z).
    spectral_radius : float
        max |z| (0 for a loop without states).
    """

    rate_hz: float
    poles: np.ndarray
    spectral_radius: float

    @property
    def stable(self) -> bool:
        return self.spectral_radius < 1.0 - _UNIT_CIRCLE_MARGIN

    def __repr__(self) -> str:
        return (f"SampledLoop({'stable' if self.stable else 'UNSTABLE'} at {self.rate_hz:g} Hz, "
                f"spectral radius {self.spectral_radius:.6g})")


# A pole counts as inside the unit circle when |z| < 1 - this (a double-integrator plant's poles at 1 are not).
_UNIT_CIRCLE_MARGIN = 1e-12


def sampled_loop(plant, discrete: DiscreteController) -> SampledLoop:
    """Close ``discrete`` (u = K(z) (r - y)) around ``plant`` (continuous SISO, proper) held by a zero-order hold.

    The loop is the simulator's (:func:`studies.simulation.plant_loop.close_sampled_loop`), with the
    controller exactly as exported (its Tustin image at ``discrete.rate_hz``, prewarped or not).
    """
    import control

    from studies.simulation.plant_loop import close_sampled_loop

    if not isinstance(plant, (control.StateSpace, control.TransferFunction)):
        raise InvalidArgumentError("plant", plant, "a control.StateSpace or control.TransferFunction")
    if not isinstance(discrete, DiscreteController):
        raise InvalidArgumentError("discrete", discrete, "a DiscreteController (from tustin)")
    loop = close_sampled_loop(plant, (discrete.A, discrete.B, discrete.C, discrete.D), rate_hz=discrete.rate_hz)
    return SampledLoop(rate_hz=discrete.rate_hz, poles=loop.poles, spectral_radius=loop.spectral_radius)
