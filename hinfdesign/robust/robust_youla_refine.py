r"""Certified refinement of a robust Youla design for a real inertia interval (sequential convex programming).

References: Lipp and Boyd, "Variations and extension of the convex-concave
procedure", *Optimization and Engineering* 17 (2016) 263-287 (linearising the
concave part gives a convex inner approximation, so every iterate stays
feasible); Dinkelbach, "On nonlinear fractional programming", *Management
Science* 13 (1967) 492-498 (a ratio objective as a sequence of difference
objectives); Boyd and Barratt, *Linear Controller Design: Limits of
Performance* (1991), Ch. 10 and 14 (specifications convex in Q, cutting planes).

Derivation
----------
With g = I_0/I = 1 + delta, delta in [-r, r] real (:mod:`hinfdesign.robust.robust_youla`),
W S_g = W S_0/(1 + delta T_0), so the exact robust-performance condition at
level gamma is

    |W S_0(j w)| <= gamma |1 + delta T_0(j w)|      for every delta in [-r, r], w >= 0,

a reverse-convex constraint in Q (the modulus on the right is convex, not
concave). For fixed w, |1 + delta T_0|^2 is a convex quadratic in delta with its
minimum at delta*(w) = -Re T_0/|T_0|^2 clipped to [-r, r]: the worst real
perturbation (an end point or that interior point). At an iterate c_k let
phi = d_k/|d_k|, d_k = 1 + delta T_0(c_k). Since |z| >= Re(conj(phi) z) for
every z, the constraint

    |W S_0(c)| <= gamma_k Re(conj(phi) (1 + delta T_0(c))) + t |d_k|

is a second-order cone in (c, t) and implies |W S_0(c)| <= gamma_k |1 + delta T_0(c)| + t |d_k|
at the sampled (delta, w): a convex inner approximation, tight at c_k (CCP).
gamma_k is the exact worst case of the iterate, so c_k is feasible with
t <= 0 and minimising t (the Dinkelbach step for the ratio) decreases the
sampled worst case. Samples: delta at the interval ends and interior points,
plus delta*(w) of the iterate at every grid frequency, plus cutting planes
(w, delta) at the exact worst (I, w) of every candidate (delta = I_0/I - 1)
and at the peaks of its exact envelope max_delta |W S_0|/|1 + delta T_0| on a
dense grid. A trust region on the scaled coefficients and the gain budget
|C S_0| <= c_max complete each SOCP.

Certification: a step is accepted only if the exact worst case over the
interval of the returned (reduced) controller, computed by
:func:`hinfdesign.robust.robustness.worst_case_weighted_sensitivity` together with the
exact robust-stability set, is finite (robustly stable) and lower than the
best so far; otherwise the trust region shrinks. The best certified design is
kept, so the refinement is never worse than its start.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from hinfdesign.errors import SolverError
from hinfdesign._convex import solve_with_clarabel
from hinfdesign.robust.envelope import Envelope
from hinfdesign.solver_status import is_accepted
from hinfdesign.synthesis.youla.design import youla_affine_maps

__all__ = ["RefinementStep", "RobustRefinement", "refine_robust_youla", "real_delta_envelope"]

# Interior delta samples per grid frequency besides the two ends and delta*(w) (odd: includes 0).
_DELTA_SAMPLES = 5
# Trust region (2-norm of the scaled coefficients): start, growth on acceptance, shrink on rejection, floor.
_TRUST_START = 0.3
_TRUST_GROW = 1.5
_TRUST_SHRINK = 0.4
_TRUST_MIN = 1e-4
# A step must lower the certified worst case by this much (relative) to count as progress.
_ACCEPT_RTOL = 1e-6
# Stop after this many consecutive steps without relative progress of _STALL_RTOL.
_STALL_STEPS = 2
_STALL_RTOL = 1e-4
# Peaks of each candidate's dense envelope added as frequency cuts.
_PEAKS_PER_STEP = 6


@dataclass(frozen=True)
class RefinementStep:
    """One SCP step: the sampled prediction, the exact worst case of the candidate, and the verdict."""

    iteration: int
    predicted: float
    worst_case: float
    accepted: bool
    trust_radius: float
    samples: int

    def __str__(self) -> str:
        verdict = "accepted" if self.accepted else "rejected"
        return (f"step {self.iteration}: sampled level {self.predicted:.6g}, exact worst case "
                f"{self.worst_case:.6g} ({verdict}, trust {self.trust_radius:.3g}, {self.samples} samples)")


@dataclass(frozen=True)
class RobustRefinement:
    """The best certified coefficients and the history (module docstring)."""

    coefficients: np.ndarray
    initial_worst_case: float
    worst_case: float
    steps: tuple[RefinementStep, ...]
    seconds: float

    @property
    def accepted(self) -> int:
        return sum(step.accepted for step in self.steps)

    def to_dict(self) -> dict:
        """The refinement's record as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"initial_worst_case": self.initial_worst_case, "worst_case": self.worst_case,
                "iterations": len(self.steps), "accepted": self.accepted, "seconds": self.seconds,
                "history": [{"iteration": s.iteration, "predicted": s.predicted, "worst_case": s.worst_case,
                             "accepted": s.accepted, "trust_radius": s.trust_radius, "samples": s.samples}
                            for s in self.steps]}

    def __str__(self) -> str:
        return (f"SCP refinement: exact worst case {self.initial_worst_case:.6g} -> {self.worst_case:.6g} "
                f"({self.accepted}/{len(self.steps)} steps accepted, {self.seconds:.3g} s)")


def real_delta_envelope(weighted_s, complementary, radius: float) -> Envelope:
    """max over real |delta| <= r of |W S_0|/|1 + delta T_0| per sample, and the maximising delta.

    The minimiser of the convex quadratic |1 + delta T_0|^2 is -Re T_0/|T_0|^2,
    clipped to [-r, r]. The value is inf where 1 + delta T_0 = 0 for some admissible delta.

    Parameters
    ----------
    weighted_s, complementary : array_like
        W S_0 and T_0 at the samples (complex).
    radius : float
        r, the bound on the real perturbation delta.

    Returns
    -------
    Envelope
        ``value`` the worst case per sample, ``maximiser`` the delta attaining it.
    """
    ws, t = np.asarray(weighted_s), np.asarray(complementary)
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.clip(np.where(np.abs(t) > 0, -t.real / np.abs(t) ** 2, 0.0), -radius, radius)
        value = np.abs(ws) / np.abs(1.0 + delta * t)
    return Envelope(value=np.where(np.isnan(value), np.inf, value), maximiser=delta)


class _Samples:
    """Affine rows (W S_0, T_0, C S_0 as a + b c) at grid and cut frequencies, in scaled coefficients."""

    def __init__(self, problem, basis_size, basis_pole, scale):
        self.problem, self.basis_size, self.basis_pole, self.scale = problem, basis_size, basis_pole, scale
        self.omega = np.zeros(0)
        self.rows = None
        self.cuts: list[tuple[int, float]] = []  # (row, delta)

    def add(self, omega) -> np.ndarray:
        """Add frequencies (deduplicated); return the row index of each."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        omega = omega[np.isfinite(omega) & (omega > 0)]
        new = np.setdiff1d(np.unique(omega), self.omega)
        if new.size:
            maps = youla_affine_maps(self.problem, new, basis_size=self.basis_size, basis_pole=self.basis_pole)
            parts = [maps.weighted["w1_s"], maps.maps["T"], maps.maps["CS"]]
            block = [x for a, b in parts for x in (a, b / self.scale)]
            self.rows = block if self.rows is None else [np.concatenate([o, n]) for o, n in zip(self.rows, block)]
            self.omega = np.concatenate([self.omega, new])
        return np.array([int(np.flatnonzero(self.omega == w)[0]) for w in omega], dtype=int)

    def responses(self, z):
        ws_a, ws_b, t_a, t_b, cs_a, cs_b = self.rows
        return ws_a + ws_b @ z, t_a + t_b @ z, cs_a + cs_b @ z


def _step_problem(samples: _Samples, z_k, gamma_k, radius, floor, c_max, trust, complex_margin):
    """The linearised SOCP of the module docstring around z_k; returns (z or None if not solved, samples)."""
    ws_a, ws_b, t_a, t_b, cs_a, cs_b = samples.rows
    _, t_k, _ = samples.responses(z_k)
    delta_star = real_delta_envelope(np.ones_like(t_k), t_k, radius).maximiser
    fixed = np.linspace(-radius, radius, _DELTA_SAMPLES)
    k_rows = np.arange(t_k.size)
    rows = np.concatenate([np.repeat(k_rows, fixed.size), k_rows] + ([np.array([r for r, _ in samples.cuts])]
                                                                     if samples.cuts else []))
    deltas = np.concatenate([np.tile(fixed, t_k.size), delta_star] + ([np.array([d for _, d in samples.cuts])]
                                                                     if samples.cuts else []))
    d_k = 1.0 + deltas * t_k[rows]
    mag = np.abs(d_k)
    keep = mag > 0
    rows, deltas, d_k, mag = rows[keep], deltas[keep], d_k[keep], mag[keep]
    phi = d_k / mag
    # Re(conj(phi) (1 + delta (t_a + t_b z))) = lin0 + lin1 @ z
    lin0 = (np.conj(phi) * (1.0 + deltas * t_a[rows])).real
    lin1 = (np.conj(phi)[:, None] * deltas[:, None] * t_b[rows]).real
    a, b = ws_a[rows] / floor, ws_b[rows] / floor
    z, t = cp.Variable(z_k.size), cp.Variable()
    lhs = cp.norm(cp.vstack([a.real + b.real @ z, a.imag + b.imag @ z]), 2, axis=0)
    cs_a_u, cs_b_u = cs_a / c_max, cs_b / c_max
    gain = cp.norm(cp.vstack([cs_a_u.real + cs_b_u.real @ z, cs_a_u.imag + cs_b_u.imag @ z]), 2, axis=0)
    constraints = [lhs <= (gamma_k / floor) * (lin0 + lin1 @ z) + cp.multiply(mag, t), gain <= 1.0,
                   cp.norm(z - z_k, 2) <= trust]
    if complex_margin is not None:
        complementary = cp.norm(cp.vstack([t_a.real + t_b.real @ z, t_a.imag + t_b.imag @ z]), 2, axis=0)
        constraints.append(radius * complementary <= 1.0 - complex_margin)
    problem = cp.Problem(cp.Minimize(t), constraints)
    try:  # an inaccurate step is harmless: every candidate is certified exactly
        solve_with_clarabel(problem, what="a refinement step", max_iter=300)
    except SolverError:
        return None, rows.size
    if not is_accepted(problem.status):
        return None, rows.size
    return np.asarray(z.value), rows.size


def refine_robust_youla(problem, coefficients, *, omega, radius: float, centre_inertia: float, floor: float,
                        c_max: float, certify, basis_size: int, basis_pole=None, dense_omega=None,
                        max_iterations: int = 20, complex_margin: float | None = None) -> RobustRefinement:
    """Sequential convex refinement of Youla coefficients on the exact real-interval worst case.

    Parameters
    ----------
    problem : MixedSensitivityProblem
        The paper's problem at the centre inertia I_0 (its W1 is the weight W).
    coefficients : ndarray
        The starting coefficients (a design of :func:`hinfdesign.robust.robust_youla.robust_youla_design`).
    omega : array_like
        Design grid (rad/s); 0 and inf are dropped (|W S_g| is fixed there).
    radius, centre_inertia : float
        r and I_0 of the interval (g = I_0/I = 1 + delta, |delta| <= r).
    floor : float
        |W(inf)|, the unit of the SOCP's level (keeps it near 1).
    c_max : float
        Gain budget on |C S_0| at the grid frequencies.
    certify : callable
        coefficients -> WorstCaseSensitivity of the controller that would be returned
        (exact over the interval; value inf when not robustly stable).
    basis_size, basis_pole
        The Laguerre basis of the start (:func:`hinfdesign.synthesis.youla.design.youla_affine_maps`).
    dense_omega : array_like, optional
        Grid on which each candidate's envelope peaks are located for cuts.
    max_iterations : int
        SCP steps (each one SOCP and one exact worst case).

    Returns
    -------
    RobustRefinement
        The best certified coefficients; ``worst_case`` <= ``initial_worst_case``.

    Raises
    ------
    SolverError
        If the starting point itself is not robustly stable (nothing to refine from).
    """
    started = time.perf_counter()
    start = certify(coefficients)
    if not math.isfinite(start.value):
        raise SolverError("the start of the refinement is not robustly stable", solver="scp", status="unstable")
    scale_maps = youla_affine_maps(problem, np.asarray(omega, dtype=float), basis_size=basis_size,
                                   basis_pole=basis_pole)
    finite = np.all(np.isfinite(scale_maps.weighted["w1_s"][1]), axis=1)
    scale = np.linalg.norm(np.vstack([scale_maps.weighted["w1_s"][1][finite], scale_maps.maps["T"][1][finite]]),
                           axis=0)
    scale[scale == 0] = 1.0
    samples = _Samples(problem, basis_size, basis_pole, scale)
    samples.add(omega)
    dense = _Samples(problem, basis_size, basis_pole, scale)
    dense.add(np.geomspace(1e-2, 1e4, 2000) if dense_omega is None else dense_omega)

    def add_cuts(z, worst):
        if math.isfinite(worst.frequency) and worst.frequency > 0 and math.isfinite(worst.inertia):
            row = samples.add([worst.frequency])[0]
            samples.cuts.append((int(row), float(np.clip(centre_inertia / worst.inertia - 1.0, -radius, radius))))
        ws, t, _ = dense.responses(z)
        value = real_delta_envelope(ws, t, radius).value
        peaks = np.flatnonzero((value[1:-1] >= value[:-2]) & (value[1:-1] >= value[2:])) + 1
        peaks = peaks[np.argsort(-value[peaks])][:_PEAKS_PER_STEP]
        samples.add(dense.omega[peaks])
        if complex_margin is not None:
            samples.add(dense.omega[[int(np.argmax(np.abs(t)))]])

    best_z, best = coefficients * scale, start
    add_cuts(best_z, best)
    trust, steps, stall = _TRUST_START * max(1.0, float(np.linalg.norm(best_z))), [], 0
    for iteration in range(1, max_iterations + 1):
        z, count = _step_problem(samples, best_z, best.value, radius, floor, c_max, trust, complex_margin)
        if z is None:
            trust *= _TRUST_SHRINK
            steps.append(RefinementStep(iteration, math.nan, math.inf, False, trust, count))
            if trust < _TRUST_MIN:
                break
            continue
        ws, t, _ = samples.responses(z)
        predicted = float(np.max(real_delta_envelope(ws, t, radius).value))
        worst = certify(z / scale)
        accepted = math.isfinite(worst.value) and worst.value < best.value * (1 - _ACCEPT_RTOL)
        add_cuts(z, worst)
        if accepted:
            stall = stall + 1 if worst.value > best.value * (1 - _STALL_RTOL) else 0
            best_z, best = z, worst
            trust *= _TRUST_GROW
        else:
            stall += 1
            trust *= _TRUST_SHRINK
        steps.append(RefinementStep(iteration, predicted, worst.value, accepted, trust, count))
        if stall >= _STALL_STEPS or trust < _TRUST_MIN:
            break
    return RobustRefinement(coefficients=best_z / scale, initial_worst_case=start.value, worst_case=best.value,
                            steps=tuple(steps), seconds=time.perf_counter() - started)
