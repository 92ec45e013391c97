r"""The loop as it runs on a computer: the controller's band at a sample rate, and the sampled loop's certificate.

A continuous controller C(s) runs at a rate f_s as its Tustin (bilinear) map
z = (1 + s T/2)/(1 - s T/2), T = 1/f_s, which sends the frequency w to
(2/T) tan(w T/2) (Franklin, Powell and Workman, *Digital Control of Dynamic
Systems*, 3rd ed., 1998, Sec. 6.3). The map is faithful for dynamics well below
the Nyquist frequency pi f_s: a controller pole of modulus at most
``TUSTIN_BAND_FRACTION`` = 0.1 of it (w T/2 <= 0.157) is moved by less than 1 %
(tan(x)/x - 1 = 0.83 % at x = 0.157). :func:`controller_band` is that bound in rad/s.

The sampled loop (:func:`certify_sampled`) is the plant discretised with a
zero-order hold (exact for a computer's D/A converter, Franklin et al. Sec. 6.2)
in feedback with the Tustin controller. Its weighted sensitivity

    ||[W1d Sd; W2d Cd Sd; W3d Td]||_inf  on the unit circle,
    Sd = 1/(1 + Gd Cd), Td = Gd Cd Sd,

is reported as the *sampled gamma*, with the weights discretised by Tustin as
well (the weights are frequency-shaped specifications; the bilinear map keeps
their gains and only warps their frequency axis, so a continuous gamma of 1 on
the weights means the same on the circle). The norm of a stable discrete system
equals that of its inverse-bilinear continuous image s = (2/T)(z - 1)/(z + 1)
(the unit circle maps onto the imaginary axis), which is certified by the
Hamiltonian method (:func:`hinfdesign.numerics.norms.hinf_norm`); a weight with
a pole on the unit circle (an integrator, cancelled by the loop) makes the stacked
realisation non-stable, and the norm is then the maximum over a dense grid on the
circle refined at its peaks (a lower bound, stated in ``method``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.numerics.reduction import split_modes
from hinfdesign.validation import require_positive

__all__ = ["TUSTIN_BAND_FRACTION", "SampledCertificate", "certify_sampled", "controller_band",
           "fastest_pole", "discretize_loop", "within_band"]

#: Controller poles within this fraction of the Nyquist frequency move less than 1 % under Tustin.
TUSTIN_BAND_FRACTION = 0.1
# A discrete pole counts as inside the unit circle when |z| < 1 - this.
_UNIT_CIRCLE_MARGIN = 1e-12
_GRID_POINTS = 4000
_REFINED_PEAKS = 8


@dataclass(frozen=True)
class SampledCertificate:
    """The sampled loop's stability and weighted-sensitivity norm at one rate.

    Attributes
    ----------
    rate_hz : float
    gamma : float
        The sampled gamma (inf when the sampled loop is unstable).
    gamma_continuous : float
        The continuous loop's certified gamma, for comparison.
    stable : bool
    spectral_radius : float
        Largest |z| of the sampled closed loop's poles.
    peak_frequency : float
        rad/s of the sampled peak (theta / T).
    fastest_controller_pole : float
        rad/s, the largest |p| of the continuous controller's poles.
    band : float
        rad/s, :func:`controller_band` at ``rate_hz``.
    method : str
        "hamiltonian" (certified on the inverse-bilinear image) or "grid" (refined dense grid, a lower bound).
    """

    rate_hz: float
    gamma: float
    gamma_continuous: float
    stable: bool
    spectral_radius: float
    peak_frequency: float
    fastest_controller_pole: float
    band: float
    method: str

    @property
    def in_band(self) -> bool:
        """Whether every controller pole lies in the band where Tustin is faithful."""
        return self.fastest_controller_pole <= self.band

    def to_dict(self) -> dict:
        return {"rate_hz": self.rate_hz, "gamma": self.gamma, "gamma_continuous": self.gamma_continuous,
                "stable": self.stable, "spectral_radius": self.spectral_radius,
                "peak_frequency": self.peak_frequency, "fastest_controller_pole": self.fastest_controller_pole,
                "band": self.band, "in_band": self.in_band, "method": self.method}

    def __str__(self) -> str:
        loop = "stable" if self.stable else "UNSTABLE"
        return (f"sampled at {self.rate_hz:g} Hz: {loop}, sampled gamma {self.gamma:.7g} "
                f"(continuous {self.gamma_continuous:.7g}), fastest controller pole {self.fastest_controller_pole:.4g}"
                f" rad/s (band {self.band:.4g})")


def controller_band(rate_hz: float) -> float:
    """The largest controller pole modulus (rad/s) that Tustin at ``rate_hz`` moves by less than 1 % (module docstring)."""
    rate_hz = require_positive("rate_hz", rate_hz)
    return TUSTIN_BAND_FRACTION * math.pi * rate_hz


def fastest_pole(system) -> float:
    """Largest |p| over the poles of ``system`` (rad/s; 0 for a static gain)."""
    a = np.asarray(control.ss(system).A, dtype=float)
    return float(np.max(np.abs(np.linalg.eigvals(a)))) if a.size else 0.0


def within_band(controller, band: float) -> control.StateSpace:
    """``controller`` with its stable modes faster than ``band`` (rad/s) replaced by their DC gain.

    The modes with |p| > band are split off additively (:func:`hinfdesign.numerics.reduction.split_modes`)
    and each contributes its steady-state gain -C_f A_f^-1 B_f to D (singular perturbation,
    Kokotovic, Khalil and O'Reilly 1986): the low-frequency response is kept and the fast
    dynamics, which Tustin at the rate would distort, are gone. Non-stable fast modes are kept.
    """
    k = control.ss(controller)
    a, b, c, d = (np.asarray(x, dtype=float) for x in (k.A, k.B, k.C, k.D))
    if not a.size:
        return k
    (a1, b1, c1, d1), (a2, b2, c2) = split_modes(
        a, b, c, d, lambda re, im: not (np.hypot(re, im) > band and re < 0.0))
    if not a2.size:
        return k
    return control.ss(a1, b1, c1, d1 - c2 @ np.linalg.solve(a2, b2))


def discretize_loop(problem, controller, rate_hz: float) -> dict:
    """ZOH plant, Tustin controller and Tustin weights at ``rate_hz`` (module docstring), as discrete StateSpace."""
    period = 1.0 / require_positive("rate_hz", rate_hz)
    out = {"plant": control.c2d(control.ss(problem.plant), period, "zoh"),
           "controller": control.c2d(control.ss(controller), period, "tustin")}
    for name, weight in problem.weights().items():
        out[name[:2]] = control.c2d(control.ss(weight), period, "tustin")
    return out


def _stacked_realisation(loop: dict):
    g, c = loop["plant"], loop["controller"]
    gc = control.series(c, g)
    maps = {"w1": control.feedback(_unit(g.dt), gc),
            "w2": control.feedback(c, g), "w3": control.feedback(gc, _unit(g.dt))}
    rows = [control.series(maps[name], loop[name]) for name in ("w1", "w2", "w3") if name in loop]
    stacked = rows[0]
    for row in rows[1:]:
        stacked = control.append(stacked, row)
    # stack the outputs of a common input: append makes a block-diagonal system; sum its inputs
    return control.ss(stacked.A, stacked.B @ np.ones((stacked.ninputs, 1)), stacked.C, stacked.D @
                      np.ones((stacked.ninputs, 1)), g.dt)


def _unit(dt):
    return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)), dt)


def _inverse_bilinear(system, period: float) -> control.StateSpace:
    """H(s) = Hd((1 + s T/2)/(1 - s T/2)) as a continuous StateSpace (needs no pole at z = -1).

    With alpha = 2/T: A = alpha (I + Ad)^-1 (Ad - I), B = (I + Ad)^-1 Bd, C = Cd (alpha I - A),
    D = Dd - Cd (I + Ad)^-1 Bd (substitute z into Cd (zI - Ad)^-1 Bd + Dd).
    """
    ad, bd, cd, dd = (np.asarray(x, dtype=float) for x in (system.A, system.B, system.C, system.D))
    alpha = 2.0 / period
    eye = np.eye(ad.shape[0])
    a = alpha * np.linalg.solve(eye + ad, ad - eye)
    b = np.linalg.solve(eye + ad, bd)
    return control.ss(a, b, cd @ (alpha * eye - a), dd - cd @ b)


def _circle_gain(loop: dict, theta: np.ndarray) -> np.ndarray:
    z = np.exp(1j * np.asarray(theta, dtype=float))

    def at(system):
        return np.asarray(system(z), dtype=complex).reshape(-1)

    g, c = at(loop["plant"]), at(loop["controller"])
    s = 1.0 / (1.0 + g * c)
    maps = {"w1": s, "w2": c * s, "w3": g * c * s}
    total = np.zeros(z.size)
    for name in ("w1", "w2", "w3"):
        if name in loop:
            total += np.abs(at(loop[name]) * maps[name]) ** 2
    return np.sqrt(total)


def _grid_norm(loop: dict, period: float) -> tuple[float, float]:
    theta = np.unique(np.concatenate([np.geomspace(1e-7 * math.pi, math.pi, _GRID_POINTS),
                                      np.linspace(0.0, math.pi, _GRID_POINTS)[1:]]))
    gains = _circle_gain(loop, theta)
    best, best_theta = float(gains[-1]), math.pi
    peaks = [i for i in range(1, theta.size - 1) if gains[i] >= gains[i - 1] and gains[i] >= gains[i + 1]]
    for i in sorted(peaks, key=lambda i: -gains[i])[:_REFINED_PEAKS]:
        found = scipy.optimize.minimize_scalar(lambda t: -_circle_gain(loop, np.array([t]))[0],
                                               bounds=(theta[i - 1], theta[i + 1]), method="bounded",
                                               options={"xatol": 1e-12 * theta[i + 1]})
        value = max(-float(found.fun), float(gains[i]))
        if value > best:
            best, best_theta = value, float(found.x) if -found.fun >= gains[i] else float(theta[i])
    return best, best_theta / period


def certify_sampled(problem, controller, *, rate_hz: float, gamma_continuous: float = math.nan) -> SampledCertificate:
    """Certify the sampled loop of ``controller`` on ``problem`` at ``rate_hz`` (module docstring).

    Parameters
    ----------
    problem : MixedSensitivityProblem
    controller : control.StateSpace or control.TransferFunction
        The continuous controller, run as its Tustin map.
    rate_hz : float
        Sample rate of the loop.
    gamma_continuous : float, optional
        The continuous certified gamma, carried for the report.

    Returns
    -------
    SampledCertificate
    """
    rate_hz = require_positive("rate_hz", rate_hz)
    if not isinstance(controller, (control.StateSpace, control.TransferFunction)):
        raise InvalidArgumentError("controller", type(controller).__name__, "a control.StateSpace or TransferFunction")
    period = 1.0 / rate_hz
    loop = discretize_loop(problem, controller, rate_hz)
    closed = control.feedback(control.series(loop["controller"], loop["plant"]), _unit(period))
    poles = np.linalg.eigvals(np.asarray(closed.A, dtype=float)) if closed.nstates else np.zeros(0)
    radius = float(np.max(np.abs(poles))) if poles.size else 0.0
    common = {"rate_hz": rate_hz, "gamma_continuous": float(gamma_continuous), "spectral_radius": radius,
              "fastest_controller_pole": fastest_pole(controller), "band": controller_band(rate_hz)}
    if radius >= 1.0 - _UNIT_CIRCLE_MARGIN:
        return SampledCertificate(gamma=math.inf, stable=False, peak_frequency=math.nan, method="unstable", **common)
    stacked = _stacked_realisation(loop)
    inside = stacked.nstates == 0 or \
        float(np.max(np.abs(np.linalg.eigvals(np.asarray(stacked.A, dtype=float))))) < 1.0 - 1e-9
    grid_value, grid_peak = _grid_norm(loop, period)
    if inside:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            cert = hinf_norm(_inverse_bilinear(stacked, period))
        value = max(cert.value, grid_value)
        peak = grid_peak if grid_value >= cert.value else \
            (2.0 / period) * math.atan(cert.peak_frequency * period / 2.0) if math.isfinite(cert.peak_frequency) \
            else math.pi / period
        return SampledCertificate(gamma=value, stable=True, peak_frequency=peak, method="hamiltonian", **common)
    return SampledCertificate(gamma=grid_value, stable=True, peak_frequency=grid_peak, method="grid", **common)
