r"""Reference trajectories gamma_des(t) with their first two derivatives.

The acceleration feedforward of Section 5 (tau = I_hat gamma_ddot_des + C e)
needs gamma_ddot_des, so every trajectory returns position, velocity and
acceleration analytically (a CSV file is interpolated by a C^2 cubic spline).

Angles are absolute joint angles in rad; most trajectories move about a
``center`` that defaults to psi/2 of the default geometry (pi/4), mid range,
where the actuators' moment arms are balanced.

- :class:`StepTrajectory`: a jump of ``amplitude`` at ``t0`` (velocity and
  acceleration zero: the impulse is not fed forward).
- :class:`QuinticTrajectory`: rest-to-rest point-to-point motion
  s(u) = 10 u^3 - 15 u^4 + 6 u^5, u = (t - t0)/T (zero velocity and
  acceleration at both ends).
- :class:`SineTrajectory`: center + A sin(2 pi f t).
- :func:`experiment_trajectory`: the paper's experiment-like motion. Figures 5
  and 6 are not legible in our copy; we take the motion they describe in words
  (point-to-point joint motions tracked by both controllers) as quintic moves
  center -> center + A -> center - A -> center, A = 0.5 rad, 1 s per move with
  0.5 s rests (a peak acceleration of 5.77 A/T^2 = 2.9 rad/s^2), then 5.5 s at
  rest (10.5 s in all) so that a slowly diverging loop shows itself.
- :class:`TabulatedTrajectory`: columns ``time`` and ``angle`` (rad) from a CSV file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from allocation.kinematics import DEFAULT_GEOMETRY, JointGeometry
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_finite, require_finite_array, require_positive

__all__ = [
    "TRAJECTORY_NAMES",
    "DEFAULT_CENTER",
    "TrajectorySamples",
    "StepTrajectory",
    "QuinticTrajectory",
    "SineTrajectory",
    "PiecewiseQuinticTrajectory",
    "TabulatedTrajectory",
    "experiment_trajectory",
    "load_csv_trajectory",
    "make_trajectory",
    "check_within_range",
    "check_sampled",
    "ALIASED_FRACTION",
]

TRAJECTORY_NAMES = ("step", "quintic", "sine", "experiment", "csv")
#: A tabulated trajectory is refused when this fraction of its RMS variation lies above the Nyquist frequency.
ALIASED_FRACTION = 0.01
#: psi/2 of the default geometry: mid range.
DEFAULT_CENTER = DEFAULT_GEOMETRY.psi / 2.0


@dataclass(frozen=True)
class TrajectorySamples:
    """gamma_des, its velocity and acceleration at the times ``time`` (rad, rad/s, rad/s^2)."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


class _Trajectory:
    name = "trajectory"

    def sample(self, time) -> TrajectorySamples:
        t = require_finite_array("time", time, ndim=(1,))
        pos, vel, acc = self._evaluate(t)
        return TrajectorySamples(time=t, position=pos, velocity=vel, acceleration=acc)

    def _evaluate(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def default_duration(self) -> float:
        return 10.0


@dataclass(frozen=True)
class StepTrajectory(_Trajectory):
    """gamma_des = center for t < t0, center + amplitude after."""

    amplitude: float = 0.2
    t0: float = 0.5
    center: float = DEFAULT_CENTER
    name = "step"

    def _evaluate(self, t):
        pos = self.center + self.amplitude * (t >= self.t0)
        return pos, np.zeros_like(t), np.zeros_like(t)

    @property
    def default_duration(self) -> float:
        return self.t0 + 4.0

    def __str__(self) -> str:
        return f"step of {self.amplitude:g} rad at t = {self.t0:g} s from {self.center:.4g} rad"


def _quintic(u):
    """s, s', s'' of s(u) = 10 u^3 - 15 u^4 + 6 u^5 on [0, 1], clamped outside."""
    u = np.clip(u, 0.0, 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    ds = 30.0 * u**2 * (1.0 - u) ** 2
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return s, ds, dds


@dataclass(frozen=True)
class QuinticTrajectory(_Trajectory):
    """Rest-to-rest move from ``start`` to ``end`` in ``move_time`` s, beginning at ``t0``."""

    start: float = DEFAULT_CENTER
    end: float = DEFAULT_CENTER + 0.5
    move_time: float = 1.0
    t0: float = 0.5
    name = "quintic"

    def __post_init__(self):
        require_positive("move_time", self.move_time)

    def _evaluate(self, t):
        s, ds, dds = _quintic((t - self.t0) / self.move_time)
        d = self.end - self.start
        return self.start + d * s, d * ds / self.move_time, d * dds / self.move_time**2

    @property
    def default_duration(self) -> float:
        return self.t0 + self.move_time + 2.0

    def __str__(self) -> str:
        return f"quintic move {self.start:.4g} -> {self.end:.4g} rad in {self.move_time:g} s"


@dataclass(frozen=True)
class SineTrajectory(_Trajectory):
    """gamma_des = center + amplitude sin(2 pi frequency t)."""

    amplitude: float = 0.2
    frequency: float = 0.5
    center: float = DEFAULT_CENTER
    name = "sine"

    def __post_init__(self):
        require_positive("frequency", self.frequency)

    def _evaluate(self, t):
        w = 2.0 * math.pi * self.frequency
        return (self.center + self.amplitude * np.sin(w * t), self.amplitude * w * np.cos(w * t),
                -self.amplitude * w**2 * np.sin(w * t))

    def __str__(self) -> str:
        return f"sine of {self.amplitude:g} rad at {self.frequency:g} Hz about {self.center:.4g} rad"


@dataclass(frozen=True)
class PiecewiseQuinticTrajectory(_Trajectory):
    """Quintic rest-to-rest moves through ``waypoints``, each ``move_time`` long, with ``rest`` s between."""

    waypoints: tuple[float, ...]
    move_time: float = 1.0
    rest: float = 0.5
    name = "experiment"

    def __post_init__(self):
        require_positive("move_time", self.move_time)
        if len(self.waypoints) < 2:
            raise InvalidArgumentError("waypoints", self.waypoints, "at least two angles")

    def _evaluate(self, t):
        period = self.move_time + self.rest
        pos = np.full_like(t, self.waypoints[0])
        vel, acc = np.zeros_like(t), np.zeros_like(t)
        for i, (a, b) in enumerate(zip(self.waypoints[:-1], self.waypoints[1:])):
            s, ds, dds = _quintic((t - self.rest - i * period) / self.move_time)
            pos += (b - a) * s
            vel += (b - a) * ds / self.move_time
            acc += (b - a) * dds / self.move_time**2
        return pos, vel, acc

    @property
    def default_duration(self) -> float:
        return self.rest + (len(self.waypoints) - 1) * (self.move_time + self.rest) + 5.5

    def __str__(self) -> str:
        points = " -> ".join(f"{w:.4g}" for w in self.waypoints)
        return f"experiment-like quintic moves {points} rad, {self.move_time:g} s each, {self.rest:g} s rests"


def experiment_trajectory(*, amplitude: float = 0.5, move_time: float = 1.0, rest: float = 0.5,
                          center: float = DEFAULT_CENTER) -> PiecewiseQuinticTrajectory:
    """The experiment-like motion (module docstring): center, +A, -A, center.

    Parameters
    ----------
    amplitude : float
        A (rad).
    move_time : float
        Duration of each quintic move (s).
    rest : float
        Rest between moves (s).
    center : float
        The centre angle (rad).

    Returns
    -------
    PiecewiseQuinticTrajectory
    """
    amplitude = require_positive("amplitude", amplitude)
    return PiecewiseQuinticTrajectory(waypoints=(center, center + amplitude, center - amplitude, center),
                                      move_time=move_time, rest=rest)


@dataclass(frozen=True, eq=False)
class TabulatedTrajectory(_Trajectory):
    """A sampled angle (rad) versus time (s), interpolated by a C^2 cubic spline (held at the ends)."""

    time: np.ndarray = field(repr=False)
    angle: np.ndarray = field(repr=False)
    source: str = ""
    name = "csv"

    def __post_init__(self):
        from scipy.interpolate import CubicSpline

        t = require_finite_array("time", self.time, ndim=(1,))
        a = require_finite_array("angle", self.angle, ndim=(1,))
        if t.size < 4 or t.size != a.size or np.any(np.diff(t) <= 0):
            raise InvalidArgumentError("csv", self.source or "table",
                                       "at least 4 rows with strictly increasing time and one angle per time")
        object.__setattr__(self, "_spline", CubicSpline(t, a, bc_type="natural"))

    def _evaluate(self, t):
        tc = np.clip(t, self.time[0], self.time[-1])
        inside = (t >= self.time[0]) & (t <= self.time[-1])
        spline = self._spline  # type: ignore[attr-defined]
        return spline(tc), spline(tc, 1) * inside, spline(tc, 2) * inside

    @property
    def default_duration(self) -> float:
        return float(self.time[-1])

    def __str__(self) -> str:
        return f"tabulated trajectory ({self.time.size} rows, {self.time[-1]:g} s) from {self.source or 'memory'}"


def load_csv_trajectory(path) -> TabulatedTrajectory:
    """Read a CSV file with header columns ``time`` (s) and ``angle`` (rad) (:mod:`studies.csv_columns`).

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    TabulatedTrajectory

    Raises
    ------
    InvalidArgumentError
        If the file is missing, not a regular UTF-8 text file, larger than its parse may hold in memory, or its
        header or values are not as above.
    """
    from studies.csv_columns import read_numeric_columns

    table = read_numeric_columns(path, ("time", "angle"), name="csv")
    return TabulatedTrajectory(time=table["time"], angle=table["angle"], source=str(path))


def make_trajectory(name: str, *, amplitude: float | None = None, frequency: float = 0.5,
                    move_time: float = 1.0, center: float = DEFAULT_CENTER, csv_path=None):
    """Build a trajectory by name (``TRAJECTORY_NAMES``).

    Parameters
    ----------
    name : str
        One of ``TRAJECTORY_NAMES``.
    amplitude : float, optional
        Amplitude (rad); each trajectory has its default.
    frequency : float
        Of the sine (Hz).
    move_time : float
        Of the quintic moves (s).
    center : float
        The centre angle (rad).
    csv_path : str or Path, optional
        The file of the ``"csv"`` trajectory.

    Returns
    -------
    object
        A trajectory of :mod:`studies.simulation.trajectories`.

    Raises
    ------
    InvalidArgumentError
        For an unknown name, invalid values, ``"csv"`` without a path, or a path with another
        trajectory (it would be ignored).
    """
    center = require_finite("center", center)
    if csv_path is not None and name != "csv":
        raise InvalidArgumentError("csv", str(csv_path), f"given only with the 'csv' trajectory (not {name!r})")
    if name == "step":
        return StepTrajectory(amplitude=0.2 if amplitude is None else require_finite("amplitude", amplitude),
                              center=center)
    if name == "quintic":
        amp = 0.5 if amplitude is None else require_finite("amplitude", amplitude)
        return QuinticTrajectory(start=center, end=center + amp, move_time=move_time)
    if name == "sine":
        return SineTrajectory(amplitude=0.2 if amplitude is None else require_finite("amplitude", amplitude),
                              frequency=require_positive("frequency", frequency), center=center)
    if name == "experiment":
        return experiment_trajectory(amplitude=0.5 if amplitude is None else amplitude, move_time=move_time,
                                     center=center)
    if name == "csv":
        if csv_path is None:
            raise InvalidArgumentError("csv", None, "a CSV path for --trajectory csv")
        return load_csv_trajectory(csv_path)
    raise InvalidArgumentError("trajectory", name, "one of " + ", ".join(repr(n) for n in TRAJECTORY_NAMES))


def check_within_range(samples: TrajectorySamples, geometry: JointGeometry = DEFAULT_GEOMETRY,
                       *, margin: float = 0.05) -> None:
    """Raise unless gamma_des stays ``margin`` rad inside the valid angle range (psi - pi, pi).

    Parameters
    ----------
    samples : TrajectorySamples
        The sampled trajectory.
    geometry : JointGeometry
        The joint's kinematics.
    margin : float
        Distance (rad) to keep from the range's ends.

    Raises
    ------
    InvalidArgumentError
        If the desired angle leaves the range.
    """
    low, high = geometry.angle_range
    lo, hi = float(np.min(samples.position)), float(np.max(samples.position))
    if lo < low + margin or hi > high - margin:
        raise InvalidArgumentError("trajectory", f"angles {lo:.4g}..{hi:.4g} rad",
                                   f"angles within the joint's valid range [{low + margin:.4g}, "
                                   f"{high - margin:.4g}] rad ({margin:g} rad inside psi - pi .. pi)")


def check_sampled(trajectory, rate_hz: float) -> None:
    """Raise unless the controller's samples at ``rate_hz`` represent ``trajectory`` without aliasing.

    Shannon's sampling theorem: content at or above the Nyquist frequency ``rate_hz / 2``
    folds onto lower frequencies, so the loop would track another motion. A sine is
    refused (naming ``frequency``) at or above it. A tabulated trajectory is refused
    (naming ``rate_hz``) when more than ``ALIASED_FRACTION`` of its RMS variation lies
    above it: its spline, sampled at 8 times its own finest row interval (at most 2^20
    points), minus the straight line between its ends, Hann-windowed, and split by
    frequency with the FFT (Parseval). The other trajectories are smooth or, for the
    step, not fed forward.
    """
    nyquist = 0.5 * rate_hz
    if isinstance(trajectory, SineTrajectory):
        if trajectory.frequency >= nyquist:
            raise InvalidArgumentError("frequency", trajectory.frequency,
                                       f"below the Nyquist frequency {nyquist:g} Hz of the {rate_hz:g} Hz "
                                       "controller rate (a faster sine aliases)")
        return
    if not isinstance(trajectory, TabulatedTrajectory):
        return
    t = trajectory.time
    span = float(t[-1] - t[0])
    points = int(min(2**20, max(64, math.ceil(8 * span / float(np.min(np.diff(t)))))))
    grid = np.linspace(t[0], t[-1], points)
    angle = trajectory.sample(grid).position
    angle = (angle - np.linspace(angle[0], angle[-1], points)) * np.hanning(points)
    power = np.abs(np.fft.rfft(angle)) ** 2
    freq = np.fft.rfftfreq(points, d=span / (points - 1))
    total = float(power[1:].sum())
    above = float(power[freq >= nyquist].sum())
    if total > 0 and math.sqrt(above / total) > ALIASED_FRACTION:
        raise InvalidArgumentError("rate_hz", rate_hz,
                                   f"a rate whose Nyquist frequency ({nyquist:g} Hz) is above the content of "
                                   f"{trajectory}: {100 * math.sqrt(above / total):.3g} % of its RMS variation "
                                   "lies above it and would alias")
