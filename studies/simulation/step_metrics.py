r"""Step-response metrics: rise time (10-90 %), settling time (2 %), overshoot, peak control.

For a step from ``initial`` to the response's final value y_f (the loop's DC gain times the
step), with the normalised response z(t) = (y(t) - initial)/(y_f - initial):

- rise time: the first time z reaches 0.9 minus the first time it reaches 0.1;
- settling time: the last time |z - 1| exceeds 0.02 (after it the response stays in the band);
- overshoot: 100 max(0, max z - 1) percent, at the peak time;
- peak control: max |u(t)|.

These are the definitions of MATLAB's ``stepinfo`` and python-control's ``step_info``
(``RiseTimeLimits=(0.1, 0.9)``, ``SettlingTimeThreshold=0.02``), all times measured from the
step. :func:`sampled_step_metrics` reads them off a sampled signal, interpolating crossings
linearly between samples. :func:`loop_step_metrics` computes them for the continuous unity
feedback loop of G and C exactly: the step response is propagated by the exact transition
over a geometric time grid (x(t + h) = e^{Ah} x(t) + int_0^h e^{As} ds B, the step held
constant, so no grid step is an approximation), and each crossing and extremum is then
located on the exact response by root finding (Brent) and bounded scalar minimisation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StepMetrics", "sampled_step_metrics", "loop_step_metrics", "RISE_LIMITS", "SETTLING_BAND"]

RISE_LIMITS = (0.1, 0.9)
SETTLING_BAND = 0.02
# Points per segment of the geometric grid (the step doubles from one segment to the next).
_SEGMENT_POINTS = 400
# Transients are followed to this many time constants of the slowest closed-loop pole.
_TIME_CONSTANTS = 12.0


@dataclass(frozen=True)
class StepMetrics:
    """Metrics of one step response (module docstring); times in s from the step, None when not reached.

    Attributes
    ----------
    rise_time_s, settling_time_s, peak_time_s : float or None
    overshoot_percent : float
    final_value : float
        y_f, the value the response settles to.
    peak_control : float or None
        max |u|, when the control signal is known.
    """

    rise_time_s: float | None
    settling_time_s: float | None
    overshoot_percent: float
    peak_time_s: float | None
    final_value: float
    peak_control: float | None = None

    def to_dict(self) -> dict:
        return {"rise_time_s": self.rise_time_s, "settling_time_s": self.settling_time_s,
                "overshoot_percent": self.overshoot_percent, "peak_time_s": self.peak_time_s,
                "final_value": self.final_value, "peak_control": self.peak_control}

    def __str__(self) -> str:
        def seconds(x):
            return "not reached" if x is None else f"{x:.4g} s"
        text = (f"rise {seconds(self.rise_time_s)}, settling (2 %) {seconds(self.settling_time_s)}, "
                f"overshoot {self.overshoot_percent:.3g} %")
        # float(): a record read back from JSON spells an impulse's infinite peak "inf"
        text += "" if self.peak_control is None else f", peak control {float(self.peak_control):.4g}"
        return text + f", final value {self.final_value:.6g}"


def _first_crossing(t, z, level):
    """First time the sampled z reaches ``level`` (linear interpolation), or None."""
    above = np.flatnonzero(z >= level)
    if above.size == 0:
        return None
    i = int(above[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (level - z[i - 1]) / (z[i] - z[i - 1]) * (t[i] - t[i - 1]))


def _settling_index(z) -> int | None:
    """Index of the last sample outside the band (-1 when none is), None when the last one is outside."""
    outside = np.flatnonzero(np.abs(z - 1.0) > SETTLING_BAND)
    if outside.size and outside[-1] == z.size - 1:
        return None
    return int(outside[-1]) if outside.size else -1


def sampled_step_metrics(time, output, *, final_value: float, initial: float = 0.0, start: float = 0.0,
                         control=None) -> StepMetrics | None:
    """Metrics of a sampled step response (module docstring), or None when the step is of zero size.

    Parameters
    ----------
    time, output : array_like
        Sample times (s) and the response y at them.
    final_value : float
        y_f, the value the response settles to (e.g. the loop's DC gain times the step).
    initial : float
        The value before the step.
    start : float
        The step's time; samples before it are ignored.
    control : array_like, optional
        The control signal at the same times (for the peak control).
    """
    t, y = np.asarray(time, dtype=float), np.asarray(output, dtype=float)
    keep = t >= start
    t, y = t[keep] - start, y[keep]
    size = final_value - initial
    if t.size < 2 or size == 0.0 or not math.isfinite(size) or not np.all(np.isfinite(y)):
        return None
    z = (y - initial) / size
    low, high = (_first_crossing(t, z, level) for level in RISE_LIMITS)
    rise = None if low is None or high is None else high - low
    index = _settling_index(z)
    if index is None:
        settling = None
    elif index < 0:
        settling = 0.0
    else:
        level = 1.0 + math.copysign(SETTLING_BAND, z[index] - 1.0)
        settling = float(t[index] + (level - z[index]) / (z[index + 1] - z[index]) * (t[index + 1] - t[index]))
    peak = int(np.argmax(z))
    u = None if control is None else np.asarray(control, dtype=float)[keep]
    return StepMetrics(rise_time_s=rise, settling_time_s=settling, overshoot_percent=100.0 * max(0.0, z[peak] - 1.0),
                       peak_time_s=float(t[peak]), final_value=float(final_value),
                       peak_control=None if u is None else float(np.max(np.abs(u))))


class _ExactStep:
    """The exact step response of x' = A x + B, y = C x + D from x(0) = 0, at any time (module docstring)."""

    def __init__(self, a, b, c, d):
        self.a, self.b, self.c, self.d = a, b, c, d
        n = a.shape[0]
        self._aug = np.zeros((n + 1, n + 1))
        self._aug[:n, :n], self._aug[:n, n] = a, b[:, 0]

    def transition(self, h: float):
        from scipy.linalg import expm

        m = expm(self._aug * h)
        n = self.a.shape[0]
        return m[:n, :n], m[:n, n]

    def grid(self, h0: float, t_end: float):
        """States and times on the geometric grid: _SEGMENT_POINTS steps of h0, then of 2 h0, 4 h0, ..."""
        n = self.a.shape[0]
        times, states = [0.0], [np.zeros(n)]
        h, x, t = h0, np.zeros(n), 0.0
        while t < t_end:
            phi, gamma = self.transition(h)
            for _ in range(_SEGMENT_POINTS):
                x = phi @ x + gamma
                t += h
                times.append(t)
                states.append(x)
            h *= 2.0
        return np.array(times), np.array(states)

    def at(self, times, states, t: float, row: int = 0) -> float:
        """Output ``row`` at time t, propagated exactly from the grid point before it."""
        i = max(0, int(np.searchsorted(times, t, side="right")) - 1)
        phi, gamma = self.transition(t - times[i])
        return float(self.c[row] @ (phi @ states[i] + gamma) + self.d[row, 0])


def _refine_crossing(step, times, states, z_of, level, guess):
    """The exact time near ``guess`` (a linear-interpolated crossing) where z reaches ``level``."""
    from scipy.optimize import brentq

    i = max(1, int(np.searchsorted(times, guess)))
    lo, hi = times[i - 1], times[min(i, times.size - 1)]
    f = lambda t: z_of(step.at(times, states, t)) - level  # noqa: E731
    if f(lo) * f(hi) > 0:
        return guess
    return float(brentq(f, lo, hi, xtol=1e-14 * max(hi, 1e-300), rtol=4 * np.finfo(float).eps))


def _refine_extremum(step, times, states, index, sign, row):
    """The exact extremum of sign * output ``row`` between the grid points around ``index``: (t, value)."""
    from scipy.optimize import minimize_scalar

    lo, hi = times[max(0, index - 1)], times[min(times.size - 1, index + 1)]
    if hi <= lo:
        return float(times[index]), step.at(times, states, float(times[index]), row)
    res = minimize_scalar(lambda t: -sign * step.at(times, states, t, row), bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-12 * hi})
    value = step.at(times, states, float(res.x), row)
    grid_value = step.at(times, states, float(times[index]), row)
    return (float(res.x), value) if sign * value >= sign * grid_value else (float(times[index]), grid_value)


def _channels(plant, controller):
    """The closed loop from r (on both inputs) to y and u as one state space, and whether u holds an impulse.

    Proper G and C are connected as state spaces (no polynomials); otherwise T = q/chi and
    C S = n_C d_G/chi come from the loop's polynomials (module :mod:`hinfdesign.plant_loop`), and a
    C S of relative degree < 0 (an improper controller's impulse at the step) is left out.
    """
    import control

    from hinfdesign.numerics.polynomials import tf_coefficients, trim

    (n_g, d_g), (n_c, d_c) = tf_coefficients(plant), tf_coefficients(controller)
    if n_g.size <= d_g.size and n_c.size <= d_c.size:
        to_y = control.feedback(control.ss(plant) * control.ss(controller), 1)
        to_u = control.feedback(control.ss(controller), control.ss(plant))  # u = C (r - y)
        return control.append(to_y, to_u), False
    q = trim(np.polymul(n_g, n_c))
    chi = trim(np.polyadd(np.polymul(d_g, d_c), q))
    n_u = trim(np.polymul(n_c, d_g))
    if q.size > chi.size:
        return None, False
    impulsive = n_u.size > chi.size
    to_u = control.ss([], [], [], [[0.0]]) if impulsive else control.ss(control.tf(n_u, chi))
    return control.append(control.ss(control.tf(q, chi)), to_u), impulsive


def loop_step_metrics(plant, controller) -> StepMetrics | None:
    """Exact step metrics of the continuous unity-feedback loop of ``plant`` and ``controller``.

    The reference steps by 1 at t = 0 (module docstring); u is the controller's output.

    Returns
    -------
    StepMetrics or None
        None when the closed loop is not stable or its DC gain is 0.
    """
    system, impulsive = _channels(plant, controller)
    if system is None:
        return None
    a, b, c, d = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    b, d = b @ np.ones((2, 1)), d @ np.ones((2, 1))  # both channels see the same step
    poles = np.linalg.eigvals(a) if a.size else np.zeros(0)
    if poles.size and np.max(poles.real) >= 0.0:
        return None
    if poles.size == 0:
        final = float(d[0, 0])
        return None if final == 0.0 else StepMetrics(0.0, 0.0, 0.0, 0.0, final,
                                                     math.inf if impulsive else float(abs(d[1, 0])))
    final = float(d[0, 0] - c[0] @ np.linalg.solve(a, b[:, 0]))
    if final == 0.0 or not math.isfinite(final):
        return None
    step = _ExactStep(a, b, c, d)
    h0 = 0.02 / float(np.max(np.abs(poles)))
    t_end = _TIME_CONSTANTS / float(np.min(np.abs(poles.real)))
    times, states = step.grid(h0, t_end)
    y = states @ c[0] + d[0, 0]
    z_of = lambda value: value / final  # noqa: E731
    z = z_of(y)
    rough = sampled_step_metrics(times, y, final_value=final)
    low, high = (_first_crossing(times, z, level) for level in RISE_LIMITS)
    rise = None
    if low is not None and high is not None:
        rise = (_refine_crossing(step, times, states, z_of, RISE_LIMITS[1], high)
                - _refine_crossing(step, times, states, z_of, RISE_LIMITS[0], low))
    settling = rough.settling_time_s
    if settling:
        index = _settling_index(z)
        level = 1.0 + math.copysign(SETTLING_BAND, z[index] - 1.0)
        settling = _refine_crossing(step, times, states, z_of, level, settling)
    peak_index = int(np.argmax(z))
    peak_time, peak_value = _refine_extremum(step, times, states, peak_index, math.copysign(1.0, final), 0)
    u = states @ c[1] + d[1, 0]
    u_index = int(np.argmax(np.abs(u)))
    _, u_peak = _refine_extremum(step, times, states, u_index, math.copysign(1.0, u[u_index]), 1)
    return StepMetrics(rise_time_s=rise, settling_time_s=settling,
                       overshoot_percent=100.0 * max(0.0, z_of(peak_value) - 1.0), peak_time_s=peak_time,
                       final_value=final, peak_control=math.inf if impulsive else abs(u_peak))
