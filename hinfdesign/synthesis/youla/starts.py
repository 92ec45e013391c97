r"""Where the automatic Youla design starts: its warm starts, the basis levels, and when to start again.

References: Zhou, Doyle and Glover (1996), Thm 5.6 (the parameterisation
centred at any stabilising controller,
:mod:`hinfdesign.numerics.central_factorization`); Boyd and Barratt (1991),
Ch. 15 (Ritz approximation of Q over growing bases).

A *run* solves the convex program over the problem basis
(:mod:`hinfdesign.synthesis.youla.basis`) level by level until the certified
gamma improves by less than ``LEVEL_RTOL`` (relative), or gets worse (a level
whose program was not solved to its basis optimum). Centred at a
stabilising controller C0, Q = 0 is C0 itself, the design to beat, and a
level whose program fails keeps the best design so far; so a centred run is
never worse than its centre. A run has *converged* when its last level
improved the certified gamma by less than ``RESTART_RTOL``.

``warm_start="auto"`` (the default): a run centred at the Riccati design
(:mod:`hinfdesign.synthesis.riccati`, a tenth of a second); if Riccati fails
or that run has not converged, a run over the problem's own factors; if the
best run still has not converged (a truncation error shrinking ten-fold per
level, or a constant part that must cancel |W1(0)| = 1e8 to eight digits),
one centred at the LMI design (:mod:`hinfdesign.synthesis.lmi.design`). The
best certified design of all is kept and every start is recorded as a
:class:`StartRecord` (method, certified gamma, seconds, converged, and why it
failed). A start that fails (a design method that does not answer, a level
whose program or certificate fails before any design exists) is such a record,
never the call's error, while another start answers; a level that fails after
a design exists ends its run with the best design so far.

The centres come from routines that return a controller only
(:func:`hinfdesign.synthesis.riccati.riccati_controller`; the LMI's
controller), certified once by the run that uses them.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError, JointDesignError, SolverError
from hinfdesign.synthesis.result import certify
from hinfdesign.synthesis.youla.solution import BasisSolution

__all__ = ["automatic_design", "AutomaticDesign", "StartRecord", "WARM_STARTS", "LEVEL_RTOL", "RESTART_RTOL"]

#: The named warm starts of :func:`~hinfdesign.synthesis.youla.design.youla_synthesis` (module docstring).
WARM_STARTS = ("auto", "riccati", "lmi", "none")

#: A level that improves the certified gamma by less than this (relative) ends a run.
LEVEL_RTOL = 1e-5
#: A run whose last level still improved by more than this (relative) has not converged.
RESTART_RTOL = 1e-3
# What a failing start raises: the toolkit's own errors, and the arithmetic, linear-algebra (ValueError)
# and runtime errors of the numerical libraries underneath (SLICOT, LAPACK, Clarabel).
_START_FAILURES = (JointDesignError, ArithmeticError, ValueError, RuntimeError)
# Characters of an error message kept in a start's record.
_REASON_CHARS = 240


@dataclass(frozen=True)
class StartRecord:
    """One start of :func:`automatic_design`.

    Attributes
    ----------
    method : str
        "riccati" or "lmi" (a centre's design) or "youla (<centre>)" (a run over the basis
        levels, centred at "riccati", "lmi", "warm start" or on the "problem basis").
    certified_gamma : float
        The certified gamma of a run's best design; nan for a centre (its run certifies it, as the
        design at Q = 0) and for a start that failed.
    seconds : float
        Wall-clock time of the start.
    converged : bool or None
        Whether a run's last level improved by less than ``RESTART_RTOL`` (None for a centre).
    failure : str or None
        Why it failed: the error's type and message (None when it answered).
    """

    method: str
    certified_gamma: float
    seconds: float
    converged: bool | None = None
    failure: str | None = None

    @property
    def failed(self) -> bool:
        return self.failure is not None

    def __str__(self) -> str:
        return f"{self.method}: " + (f"failed ({self.failure})" if self.failed else f"{self.certified_gamma:.10g}")

    def __repr__(self) -> str:
        return f"StartRecord({self})"


@dataclass(frozen=True)
class Run:
    """The best design of one run over the basis levels, the levels' record and whether it converged."""

    best: BasisSolution
    levels: tuple
    converged: bool
    factorization: object

    def __repr__(self) -> str:
        return f"Run(gamma={self.best.certified_gamma:.10g}, levels={len(self.levels)}, converged={self.converged})"


@dataclass(frozen=True)
class AutomaticDesign:
    """The best run of :func:`automatic_design`, what it was centred at, and every start tried."""

    run: Run
    centred_at: str | None
    tried: tuple

    def __repr__(self) -> str:
        return f"AutomaticDesign(centred_at={self.centred_at!r}, gamma={self.run.best.certified_gamma:.10g})"


def _reason(exc: BaseException) -> str:
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= _REASON_CHARS else text[:_REASON_CHARS - 3] + "..."


def _certificate_if_stabilising(problem, controller):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        cert = certify(problem, controller)
    return cert if cert.closed_loop_stable and math.isfinite(cert.gamma) else None


def run_levels(problem, base, *, centre, max_level: int, solve: dict, solve_on_basis) -> Run:
    """One run over the levels of the problem basis, centred at ``centre`` if given (module docstring)."""
    from hinfdesign.synthesis.problem import problem_frequencies
    from hinfdesign.synthesis.youla.basis import problem_basis

    notes = solve["notes"]
    fact, warm, centre_cert = base, (), None
    if centre is not None:
        centre_cert = _certificate_if_stabilising(problem, centre)
        if centre_cert is None:
            raise InvalidArgumentError("warm_start", "a controller that does not stabilise the plant",
                                       "a stabilising controller (e.g. a Riccati or LMI design)")
        from hinfdesign.numerics.central_factorization import factorization_about
        warm = tuple(centre_cert.closed_loop_poles)
        fact = factorization_about(base, centre)
    frequencies_x = np.asarray(problem_frequencies(problem.plant, list(problem.weights().values()))) / problem.omega0
    best, previous, levels, converged = None, math.inf, [], False
    for level in range(max_level + 1):
        basis = problem_basis(problem, base, level, warm_start_poles=warm, frequencies_x=frequencies_x)
        if best is None and centre_cert is not None:
            best = BasisSolution(basis=basis, coefficients=np.zeros(basis.dimension),
                                 certified_gamma=centre_cert.gamma, solver_gamma=math.nan,
                                 status="warm start", history=(), solve_seconds=0.0)
        try:
            found = solve_on_basis(problem, fact, basis, cuts=None if best is None else best.grid_x, **solve)
        except _START_FAILURES as exc:
            if best is None:
                raise
            notes.append(f"level {level} of the problem basis failed ({_reason(exc)}): the best design of the "
                         "smaller basis (or the warm start) is kept")
            break
        levels.append({"level": level, "basis_size": basis.size, "certified_gamma": found.certified_gamma,
                       "solver_gamma": found.solver_gamma})
        if best is None or found.certified_gamma < best.certified_gamma:
            best = found
        if math.isfinite(previous) and found.certified_gamma > previous * (1.0 + RESTART_RTOL):
            # the larger basis contains the smaller one, so a worse design is a program that was not
            # solved to the basis optimum: the run has not converged
            converged = False
            break
        if math.isfinite(previous) and found.certified_gamma > previous * (1.0 - LEVEL_RTOL):
            converged = True
            break
        converged = max_level == 0 or (math.isfinite(previous)
                                       and found.certified_gamma > previous * (1.0 - RESTART_RTOL))
        previous = min(previous, found.certified_gamma)
    return Run(best=best, levels=tuple(levels), converged=converged, factorization=fact)


def _centre_of(method: str, problem, tried: list):
    """The controller of the Riccati or LMI design, or None (its failure recorded in ``tried``)."""
    started = time.perf_counter()
    try:
        if method == "riccati":
            from hinfdesign.synthesis.riccati import riccati_controller
            controller = riccati_controller(problem).controller
        else:
            from hinfdesign.synthesis.lmi.design import lmi_synthesis
            controller = lmi_synthesis(problem).controller
    except _START_FAILURES as exc:
        tried.append(StartRecord(method, math.nan, time.perf_counter() - started, failure=_reason(exc)))
        return None
    tried.append(StartRecord(method, math.nan, time.perf_counter() - started))
    return controller


def automatic_design(problem, base, *, warm_start, max_level: int, solve: dict, solve_on_basis) -> AutomaticDesign:
    """The runs that ``warm_start`` asks for (module docstring) and the best of them.

    ``warm_start`` is "auto", "riccati", "lmi", "none" or a controller.
    """
    tried: list[StartRecord] = []
    runs: list[tuple[str | None, Run]] = []
    failure = None

    def attempt(label, centre):
        nonlocal failure
        name = f"youla ({label or 'problem basis'})"
        started = time.perf_counter()
        try:
            run = run_levels(problem, base, centre=centre, max_level=max_level, solve=solve,
                             solve_on_basis=solve_on_basis)
        except _START_FAILURES as exc:
            if warm_start != "auto":
                raise
            failure = failure or exc
            tried.append(StartRecord(name, math.nan, time.perf_counter() - started, failure=_reason(exc)))
            return
        runs.append((label, run))
        tried.append(StartRecord(name, run.best.certified_gamma, time.perf_counter() - started,
                                 converged=run.converged))

    def best_run():
        return min(runs, key=lambda item: item[1].best.certified_gamma) if runs else None

    if warm_start == "none":
        attempt(None, None)
    elif not isinstance(warm_start, str):
        attempt("warm start", warm_start)
    elif warm_start in ("riccati", "lmi"):
        centre = _centre_of(warm_start, problem, tried)
        attempt(warm_start if centre is not None else None, centre)
    else:
        centre = _centre_of("riccati", problem, tried)
        if centre is not None:
            attempt("riccati", centre)
        if not runs or not best_run()[1].converged:
            attempt(None, None)
        if not runs or not best_run()[1].converged:
            centre = _centre_of("lmi", problem, tried)
            if centre is not None:
                attempt("lmi", centre)
    if not runs:
        if isinstance(failure, JointDesignError) or warm_start != "auto":
            raise failure
        raise SolverError("every start of the Youla design failed: " + "; ".join(str(t) for t in tried),
                          solver="youla", status="failed") from failure
    label, run = best_run()
    return AutomaticDesign(run=run, centred_at=label, tried=tuple(tried))
