r"""H-infinity synthesis over the Youla parameter: exact problem, finite Laguerre basis, convex program.

References: Boyd and Barratt, *Linear Controller Design: Limits of
Performance* (1991), Ch. 7 and 15 (Q-parameterisation, Ritz approximation);
Zhou, Doyle and Glover (1996), Sec. 5.4 and Thm 21.1 (bounded-real lemma).

With the coprime factors of :mod:`hinfdesign.numerics.coprime`, every stabilising
controller is C = (Y + M Q)/(X - N Q) and the weighted maps are affine in Q:

    W1 S   = (W1 M)(X - N Q),
    W2 C S = (W2 M)(Y + M Q),
    W3 T   = (W3 N)(Y + M Q),

where W1 M and W2 M are computed with the weights' imaginary-axis poles
cancelled exactly against M (the plant's poles), so nothing is regularised.
Q = c_0 + sum_k c_{k+1} phi_k(s) in an orthonormal basis: by default the
problem basis of :mod:`hinfdesign.synthesis.youla.basis` (the factors' and
weights' poles, mirrored plant zeros, a warm-start controller's closed-loop
poles and log-spaced scales), grown one level at a time until the certified
gamma improves by less than 1e-5; each level contains the previous
one, and the best certified design over the levels is returned. Warm start:
the factors can instead be centred at a stabilising controller C0
(:mod:`hinfdesign.numerics.central_factorization`), so that Q = 0 is C0 and the
result is never worse than it; by default the levels run centred at the
Riccati design, then over the problem's own factors and centred at the LMI
design while the basis has not converged
(:mod:`hinfdesign.synthesis.youla.starts`). With
``basis_size`` or ``basis_pole`` given, one Laguerre basis
(:mod:`hinfdesign.numerics.laguerre`). Two convex programs give c (Clarabel):

- ``formulation="socp"``: minimise t subject to ||z(j w_k; c)||_2 <= t on a
  frequency grid spanning the problem's corner frequencies, with cutting
  planes at every peak of the certified design
  (:mod:`hinfdesign.synthesis.youla.socp`);
- ``formulation="kyp"``: the bounded-real LMI for a realisation with (A, B)
  fixed and C(c), D(c) affine, projected on its controllable subspace in
  input-normal coordinates (:mod:`hinfdesign.synthesis.youla.kyp`).

Both optimise over the same finite basis, so they agree to solver accuracy
with each other; the basis optimum is above the true optimum by a basis
truncation error that shrinks as the basis grows.

Everything is solved in scaled frequency x = s/omega0, objective normalised by
its value at c = 0 and coefficients by their column norms. The achieved gamma
is always the certified norm of the reconstructed controller
(:func:`hinfdesign.synthesis.result.certify`), never the solver's t.

Paper's problem (G = 1/(I s^2), W of Eq. 20): for b = 3 omega_a the optimum
gamma* = 3/omega_a^2 is attained (Eq. 22). For b > 3 omega_a it is also
attained: with k = b/omega_a^3, S0 = k s^2 (s/b+1)/(s/omega_a+1)^3 (Eq. 21)
and c = b - 3 omega_a > 0, S = S0 (s+beta)/(s+beta+c) is admissible
(S = 1 + O(s^-2)) for every beta > 0 and |S W| = k |(jw+beta)/(jw+beta+c)| <= k,
so gamma = k = |W(inf)| exactly, with a second-order controller. For
b < 3 omega_a the same construction needs beta + c > 0 with |S W| peaking at
k beta/(beta+c) > k, so k is approached only as beta -> inf (a controller
pole escaping to infinity): an infimum that no finite-order controller attains.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from hinfdesign.numerics.coprime import CoprimeFactorization, rational_response, realize_common_denominator
from hinfdesign.errors import InvalidArgumentError, SolverError
from hinfdesign.solver_status import ACCEPTED, NOTED, verdict
from hinfdesign.numerics.laguerre import LaguerreBasis, laguerre_basis
from hinfdesign.synthesis.problem import OBJECTIVES, MixedSensitivityProblem
from hinfdesign.synthesis.result import DEFAULT_REDUCTION_RTOL, SynthesisResult, certify, finish_result
from hinfdesign.validation import require_choice
from hinfdesign.synthesis.youla.kyp import solve_kyp
from hinfdesign.synthesis.youla.socp import (corner_frequencies, cutting_plane_socp, frequency_grid, problem_roots,
                                             resonance_frequencies)
from hinfdesign.synthesis.youla.solution import BasisSolution
from hinfdesign.synthesis.youla.starts import WARM_STARTS, automatic_design

__all__ = ["YoulaAffineMaps", "youla_affine_maps", "youla_controller", "youla_synthesis", "default_basis_pole",
           "FORMULATIONS", "MAX_BASIS_SIZE", "BASIS_POLE_RANGE"]

FORMULATIONS = ("socp", "kyp")
DEFAULT_BASIS_SIZE = 16
#: Largest basis: the SOCP's time grows about as N^4 (measured on the paper's problem, 2-core machine:
#: N = 64 in 12 s, N = 96 in 170 s; Clarabel fails at N = 128).
MAX_BASIS_SIZE = 64
#: The Laguerre pole relative to the problem's frequency scale omega0: beyond this the basis functions are
#: numerically constant or zero over the weights' band and the program is singular.
BASIS_POLE_RANGE = (1e-4, 1e4)
# Highest level of the automatic problem basis (hinfdesign.synthesis.youla.basis).
DEFAULT_MAX_LEVEL = 2
_MAX_CUTS = 12
# Decades beyond the corner frequencies of the dense grid that locates the design's local maxima.
_DENSE_EXTRA_DECADES = 4.0
# Points per decade of that dense grid.
_DENSE_PER_DECADE = 150
# Clarabel's status when its steps stop improving before its tolerances are met: its last iterate is still a
# coefficient vector, and the design built from it is certified independently like any other (a poor one
# loses to the previous round or level), so it is kept with a note rather than ending the level.
_STALLED = "InsufficientProgress"
# V(inf) = X(inf) - N(inf) Q(inf) counts as zero (C improper) below this, relative to its larger term.
_WELL_POSED_RTOL = 1e-12
# An inaccurate solve is only warned about when the certified gamma and the solver's value differ by more than this.
_INACCURATE_GAP = 1e-6


@dataclass(frozen=True)
class YoulaAffineMaps:
    """Closed-loop maps on a frequency grid, affine in the basis coefficients c.

    For each map ``F`` in ("S", "T", "CS") and each weighted objective in
    ``weighted``, ``F(j omega_k) = a[k] + b[k] @ c`` exactly. Physical units:
    ``omega`` in rad/s, CS in (controller output)/(error). This is the
    building block for robust-performance constraints such as
    |W S0| + gamma r |T0| <= gamma (S0 = S, T0 = T here).

    Attributes
    ----------
    omega : ndarray
        Frequencies (rad/s); inf allowed.
    maps : dict
        "S", "T", "CS" -> (a, b) with a of shape (K,), b of shape (K, dimension).
    weighted : dict
        Objective name ("w1_s", "w2_cs", "w3_t") -> (a, b) for the weights present.
    basis : LaguerreBasis
        In scaled frequency (pole / omega0).
    factorization : CoprimeFactorization
    """

    omega: np.ndarray
    maps: dict
    weighted: dict
    basis: LaguerreBasis
    factorization: CoprimeFactorization

    def controller(self, coefficients) -> control.StateSpace:
        """The controller C = (Y + M Q)/(X - N Q) for these coefficients (physical units)."""
        return youla_controller(self.factorization, self.basis, coefficients)


def weighted_factors(problem: MixedSensitivityProblem, fact: CoprimeFactorization) -> dict:
    """Objective -> ((num_a, den_a), (num_b, den_b)) with objective = a + b Q (scaled)."""
    out = {}
    for name, (wn, wd) in problem.scaled_weights(fact).items():
        if name == "w3_t":
            num, den = fact.weight_times_n(wn, wd, name="w3")
        else:
            num, den = fact.weight_times_m(wn, wd, name=name[:2])
        if name == "w1_s":  # (W1 M)(X - N Q)
            part_a = (np.polymul(num, fact.x), np.polymul(den, fact.h))
            part_b = (-np.polymul(num, fact.n), np.polymul(den, fact.f))
        else:  # (W M)(Y + M Q) or (W3 N)(Y + M Q)
            part_a = (np.polymul(num, fact.y), np.polymul(den, fact.h))
            part_b = (np.polymul(num, fact.d), np.polymul(den, fact.f))
        out[name] = (part_a, part_b)
    return out


class _Evaluator:
    """Stacked weighted objectives a(x) + b(x) c at scaled frequencies x, factors computed once."""

    def __init__(self, problem, fact, basis):
        self.parts = weighted_factors(problem, fact)
        self.omega0 = problem.omega0
        self.names = [n for n in OBJECTIVES if n in self.parts]
        self.basis = basis

    def __call__(self, x) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float).ravel()
        phi = self.basis.evaluate(x)
        a = np.stack([rational_response(*self.parts[n][0], x) for n in self.names], axis=1)
        b = np.stack([rational_response(*self.parts[n][1], x)[:, None] * phi for n in self.names], axis=1)
        return a, b

    def norm_at(self, x: float, coefficients) -> float:
        a, b = self(np.array([x]))
        return float(np.linalg.norm(a[0] + b[0] @ coefficients))


def default_basis_pole(problem: MixedSensitivityProblem) -> float:
    """The Laguerre pole used when none is given: the frequency scale of W1 alone (rad/s).

    The geometric mean of W1's nonzero pole and zero magnitudes (with
    multiplicity), i.e. the performance weight's band, where the closed-loop
    bandwidth is set; the problem's omega0 when there is no W1. On the paper's
    problem (W1 only) this is omega0 itself (19.7 rad/s for omega_a = 15). With
    effort and robustness weights whose corners lie far above the loop's band
    (e.g. W2 and W3 with corners at 300-3000 rad/s beside the Eq. 20 weight),
    omega0 is pulled up to their scale (202 rad/s there) while the closed loop's
    bandwidth stays at W1's, so W1's band is the better basis pole: the certified
    gamma at N = 16 grows with the distance of the pole from it (0.2163 at the
    rule's 19.7 rad/s against 0.5428 at omega0, lower bound 0.2).
    """
    from hinfdesign.synthesis.problem import system_frequency_scale
    return problem.omega0 if problem.w1 is None else system_frequency_scale(problem.w1)


def _scaled_basis(problem: MixedSensitivityProblem, size: int, pole: float | None) -> LaguerreBasis:
    pole = default_basis_pole(problem) if pole is None else pole
    basis = laguerre_basis(size, pole)  # validates size and pole in physical units
    if basis.size > MAX_BASIS_SIZE:
        raise InvalidArgumentError("basis_size", size, f"an integer in [0, {MAX_BASIS_SIZE}] (the convex "
                                   f"program's time grows as about N^4)")
    low, high = (bound * problem.omega0 for bound in BASIS_POLE_RANGE)
    if not low <= basis.pole <= high:
        raise InvalidArgumentError("basis_pole", pole, f"a pole in [{low:.4g}, {high:.4g}] rad/s "
                                   f"({BASIS_POLE_RANGE[0]:g} to {BASIS_POLE_RANGE[1]:g} times the problem's "
                                   f"frequency scale omega0 = {problem.omega0:.4g} rad/s)")
    return LaguerreBasis(pole=basis.pole / problem.omega0, size=basis.size, constant=True)


def youla_affine_maps(problem: MixedSensitivityProblem, omega, *, basis_size: int = DEFAULT_BASIS_SIZE,
                      basis_pole: float | None = None, coprime_pole: float | None = None) -> YoulaAffineMaps:
    """Return S, T, C S and the weighted objectives on ``omega`` (rad/s) as affine maps of c.

    Parameters
    ----------
    problem : MixedSensitivityProblem
    omega : array_like
        Frequencies in rad/s (>= 0; inf allowed).
    basis_size, basis_pole : int, float
        Laguerre functions (plus a constant) and their pole (rad/s, default
        :func:`default_basis_pole`).
    coprime_pole : float, optional
        Pole of the coprime factors and the base controller (rad/s, default omega0).

    Raises
    ------
    InvalidArgumentError
        For a basis pole <= 0, an improper weight, or a weight with imaginary-axis
        poles that the plant does not share.
    """
    omega = np.asarray(omega, dtype=float).ravel()
    if np.any(omega < 0) or np.any(np.isnan(omega)):
        raise InvalidArgumentError("omega", omega.tolist()[:4], "frequencies >= 0 (inf allowed)")
    fact = problem.factorization(coprime_pole=coprime_pole)
    basis = _scaled_basis(problem, basis_size, basis_pole)
    x = omega / problem.omega0
    phi = basis.evaluate(x)
    r = fact.responses(x)
    g0 = fact.gain0
    maps = {"S": (r["M"] * r["X"], -(r["M"] * r["N"])[:, None] * phi),
            "T": (r["N"] * r["Y"], (r["N"] * r["M"])[:, None] * phi),
            "CS": (r["M"] * r["Y"] / g0, (r["M"] ** 2 / g0)[:, None] * phi)}
    weighted = {}
    for name, ((na, da), (nb, db)) in weighted_factors(problem, fact).items():
        weighted[name] = (rational_response(na, da, x), rational_response(nb, db, x)[:, None] * phi)
    return YoulaAffineMaps(omega=omega, maps=maps, weighted=weighted, basis=basis, factorization=fact)


def youla_controller(factorization: CoprimeFactorization, basis: LaguerreBasis, coefficients) -> control.StateSpace:
    """C = (Y + M Q)/(X - N Q) in state space, physical units (``basis`` in scaled frequency).

    Realisation: [U; V] = [Y; X] + [M; -N] Q, then C = U V^-1 (V(inf) = X(inf) - N(inf) Q(inf) != 0).
    Order: (n - 1) + n + basis.size for a plant of order n.
    """
    fact = factorization
    aq, bq, cq, dq = basis.parameter(coefficients)
    ah, bh, ch, dh = realize_common_denominator([fact.y, fact.x], fact.h)
    if ah.size:
        # diagonal balancing of the companion form: a central factorisation's h has roots spanning decades
        ah, (scaling, _) = scipy.linalg.matrix_balance(ah, permute=False, separate=True)
        bh, ch = bh / scaling[:, None], ch * scaling[None, :]
    af, bf, cf, df = realize_common_denominator([fact.d, -fact.n], fact.f)
    nh, nq = ah.shape[0], aq.shape[0]
    a = scipy.linalg.block_diag(ah, aq, af)
    a[nh + nq:, nh:nh + nq] = bf @ cq
    b = np.vstack([bh, bq, bf @ dq])
    c = np.hstack([ch, df @ cq, cf])
    d = dh + df @ dq
    d_v = float(d[1, 0])
    # V(inf) = X(inf) - N(inf) Q(inf) vanishes relative to its own two terms, not to U(inf): a plant
    # whose gain normalisation g0 is 1e12 has a scaled U(inf) of that order while V(inf) = X(inf) = 1
    if abs(d_v) <= _WELL_POSED_RTOL * max(abs(float(dh[1, 0])), abs(float(df[1, 0] * dq[0, 0]))):
        raise SolverError("the Youla controller is not well posed: X(inf) - N(inf) Q(inf) = 0; "
                          "change the basis or the coprime pole", solver="youla", status="ill-posed")
    a_c = a - b @ c[1:2] / d_v
    b_c = b / d_v
    c_c = c[0:1] - d[0:1] @ c[1:2] / d_v
    d_c = d[0:1] / d_v
    w0, g0 = fact.omega0, fact.gain0
    return control.ss(a_c * w0, b_c * w0, c_c / g0, d_c / g0)


def _status_check(problem_status: str, solver: str, notes: list) -> None:
    """Raise on failure; record an inaccurate solve (the caller warns if it matters for the certified gamma)."""
    if verdict(problem_status) == ACCEPTED:
        return
    if verdict(problem_status) == NOTED or str(problem_status) == _STALLED:
        accuracy = "reduced accuracy reached" if verdict(problem_status) == NOTED else "stopped without progress"
        note = (f"{solver} reported an inaccurate solution ({accuracy}); the design is certified "
                "independently; if the certified gamma is far from the solver's, try a smaller basis or a "
                "basis pole nearer the closed-loop bandwidth")
        if note not in notes:
            notes.append(note)
        return
    raise SolverError("the convex program was not solved; try a smaller basis, a basis pole nearer the "
                      "closed-loop bandwidth, or the other formulation", solver=solver, status=str(problem_status))


def _solve_on_basis(problem, fact, basis, *, formulation: str, grid_points: int, max_cuts: int, backoff: float,
                    coprime_pole, notes: list, cuts=None) -> BasisSolution:
    """Solve the SOCP (with cutting planes) or the KYP LMI over ``basis`` and certify the design.

    ``cuts`` (scaled frequencies, e.g. a smaller basis's final grid) join the SOCP's initial grid.
    """
    omega0 = problem.omega0
    evaluator = _Evaluator(problem, fact, basis)

    def certify_controller(controller):
        return certify(problem, controller, coprime_pole=coprime_pole)

    if formulation == "socp":
        basis_poles = [complex(p) for p in getattr(basis, "poles", (-basis.pole,))]
        extra = [abs(p) * omega0 for p in basis_poles]
        corners_x = corner_frequencies(problem, (*extra, fact.coprime_pole * omega0)) / omega0
        resonances_x = resonance_frequencies(np.concatenate([problem_roots(problem) / omega0, basis_poles]))
        grid_x = np.unique(np.concatenate([frequency_grid(corners_x, grid_points), resonances_x]))
        if cuts is not None:
            grid_x = np.unique(np.concatenate([grid_x, cuts]))
        decades = math.log10(corners_x.max() / corners_x.min()) + 2 * _DENSE_EXTRA_DECADES
        x_dense = np.unique(np.concatenate([
            frequency_grid(corners_x, int(_DENSE_PER_DECADE * decades), decades=_DENSE_EXTRA_DECADES),
            resonances_x]))
        found = cutting_plane_socp(
            grid_x=grid_x, evaluator=evaluator, x_dense=x_dense,
            controller_of=lambda c: youla_controller(fact, basis, c), certify_controller=certify_controller,
            max_cuts=max_cuts, notes=notes, status_check=_status_check)
        return BasisSolution(basis=basis, coefficients=found.coefficients, certified_gamma=found.certified_gamma,
                             solver_gamma=found.solver_t, status=found.status, history=found.history,
                             solve_seconds=found.solve_seconds, grid_x=found.grid_x)
    t0 = time.perf_counter()
    found = solve_kyp(evaluator.parts, basis, backoff, notes, _status_check)
    seconds = time.perf_counter() - t0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        gamma = certify_controller(youla_controller(fact, basis, found.coefficients)).gamma
    return BasisSolution(basis=basis, coefficients=found.coefficients, certified_gamma=gamma,
                         solver_gamma=found.solver_gamma, status=found.status,
                         history=({"round": 0, "solver_gamma": found.solver_gamma, "lmi_states": found.lmi_states},),
                         solve_seconds=seconds, lmi_states=found.lmi_states)


def youla_synthesis(problem: MixedSensitivityProblem, *, formulation: str = "socp",
                    basis_size: int | None = None, basis_pole: float | None = None,
                    coprime_pole: float | None = None, grid_points: int = 200, max_cuts: int = _MAX_CUTS,
                    backoff: float = 0.0, reduction_rtol: float = DEFAULT_REDUCTION_RTOL, warm_start="auto",
                    max_level: int = DEFAULT_MAX_LEVEL) -> SynthesisResult:
    """Minimise ||[W1 S; W2 C S; W3 T]||_inf over Q in a finite basis (module docstring).

    Parameters
    ----------
    problem : MixedSensitivityProblem
    formulation : {"socp", "kyp"}
        Frequency-grid SOCP with cutting planes, or the bounded-real LMI.
    basis_size, basis_pole : int, float, optional
        If either is given, one Laguerre basis of ``basis_size`` functions (default 16) with
        pole ``basis_pole`` (rad/s, default :func:`default_basis_pole`). By default the basis
        is built from the problem (:mod:`hinfdesign.synthesis.youla.basis`) and grown level by
        level until the certified gamma improves by less than 1e-5 (relative).
    coprime_pole : float, optional
        Pole of the coprime factors / base controller (rad/s); default: the factors of
        :func:`~hinfdesign.numerics.coprime.coprime_factorization` built from the plant's poles.
    grid_points : int
        Initial log grid (plus 0 and inf) for the SOCP.
    max_cuts : int
        Maximum cutting-plane rounds.
    backoff : float
        Relative gamma back-off of the KYP formulation before minimising trace(P).
    reduction_rtol : float
        Balanced-truncation tolerance of the reduced controller.
    warm_start : {"auto", "riccati", "lmi", "none"} or control.StateSpace or control.TransferFunction
        A stabilising controller at which the parameterisation is centred (Q = 0 is that
        controller, so the result is never worse than it); ``"riccati"`` and ``"lmi"`` centre
        it at that method's design; ``"auto"``: the sequence of
        :mod:`hinfdesign.synthesis.youla.starts` (Riccati-centred, then the problem's own
        factors and LMI-centred while the basis has not converged), the best kept;
        ``"none"``: the problem's own factors only. Automatic basis only; with
        ``basis_size`` or ``basis_pole``, "auto" means "none".
    max_level : int
        Highest level of the automatic basis (0 to 6).

    Returns
    -------
    SynthesisResult
        With the certified gamma of the reconstructed controller.

    Raises
    ------
    InvalidArgumentError
        Bad options or weights (see :func:`youla_affine_maps`), or a warm start that does not
        stabilise the plant.
    SolverError
        If Clarabel fails.
    """
    formulation = require_choice("formulation", formulation, FORMULATIONS)
    if isinstance(grid_points, bool) or not isinstance(grid_points, int) or grid_points < 10:
        raise InvalidArgumentError("grid_points", grid_points, "an integer >= 10")
    if isinstance(max_cuts, bool) or not isinstance(max_cuts, int) or max_cuts < 0:
        raise InvalidArgumentError("max_cuts", max_cuts, "an integer >= 0")
    if isinstance(max_level, bool) or not isinstance(max_level, int) or not 0 <= max_level <= 6:
        raise InvalidArgumentError("max_level", max_level, "an integer in [0, 6]")
    if isinstance(warm_start, str):
        warm_start = require_choice("warm_start", warm_start, WARM_STARTS)
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    omega0 = problem.omega0
    base = problem.factorization(coprime_pole=coprime_pole)
    notes: list[str] = []
    solve = dict(formulation=formulation, grid_points=grid_points, max_cuts=max_cuts, backoff=backoff,
                 coprime_pole=coprime_pole, notes=notes)
    levels, centred_at, tried = [], None, ()
    fact = base
    if basis_size is not None or basis_pole is not None:
        if not isinstance(warm_start, str):
            raise InvalidArgumentError("warm_start", "a controller", "'auto' or 'none' with basis_size or "
                                       "basis_pole (a warm start centres the automatic basis)")
        basis = _scaled_basis(problem, DEFAULT_BASIS_SIZE if basis_size is None else basis_size, basis_pole)
        best = _solve_on_basis(problem, fact, basis, **solve)
    else:
        design = automatic_design(problem, base, warm_start=warm_start, max_level=max_level, solve=solve,
                                  solve_on_basis=_solve_on_basis)
        best, levels, fact, centred_at, tried = (design.run.best, list(design.run.levels),
                                                 design.run.factorization, design.centred_at, design.tried)
    basis = best.basis
    solver_gamma = best.solver_gamma
    controller = youla_controller(fact, basis, best.coefficients)
    result = finish_result(method=f"youla-{formulation}", problem=problem, controller=controller, solver="CLARABEL",
                           solver_status=best.status, solver_gamma=solver_gamma, solve_seconds=best.solve_seconds,
                           options={
                               "formulation": formulation, "basis_size": basis.size,
                               "basis_pole": basis.pole * omega0, "coprime_pole": fact.coprime_pole * omega0,
                               "omega0": omega0, "grid_points": grid_points,
                               "backoff": backoff if formulation == "kyp" else None, "lmi_states": best.lmi_states,
                               "coefficients": best.coefficients, "levels": levels,
                               "centred_at": centred_at, "starts": list(tried)},
                           history=best.history, notes=notes, reduction_rtol=reduction_rtol)
    if notes and solver_gamma > 0 and abs(result.gamma / solver_gamma - 1) > _INACCURATE_GAP:
        warnings.warn(notes[0] + f" (solver gamma {solver_gamma:.8g}, certified {result.gamma:.8g})",
                      RuntimeWarning, stacklevel=2)
    return result
