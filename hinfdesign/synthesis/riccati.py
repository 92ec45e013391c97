r"""Riccati peer: ``control.hinfsyn`` (SLICOT SB10AD) on the regularised problem, for comparison only.

Reference: Glover and Doyle (1988); Zhou, Doyle and Glover (1996), Ch. 16
(the two-Riccati solution, which needs D12 full column rank, D21 full row
rank and no imaginary-axis zeros of [A - jwI, B1; C2, D21]).

The paper's problem violates all of these (D12 = 0, the plant's double
integrator is not driven by w, the weight's integrators are not stabilisable),
so it is regularised: the imaginary-axis poles of the plant *and* the weights
move to -epsilon omega0, and z = rho u is appended where D12 would otherwise
be rank deficient (by default only there, and as a retry when the problem
without it fails an assumption or the loop shift). The controller is
certified on the exact problem. hinfsyn starts its gamma iteration at 1e100
and can hang or abort the interpreter, so it runs in a child process under a
time limit; a timeout, crash or exception becomes a :class:`SolverError`.

A biproper plant (D22 != 0) is solved on its loop-shifted plant and the
controller recovered as K = K0 (I + D22 K0)^-1
(:mod:`hinfdesign.synthesis.generalized_plant`). hinfsyn's controller carries
a parasitic mode near omega0/rho^k (-4e9 rad/s on Skogestad and
Postlethwaite's Example 2.11 S/KS problem) that makes the closed-loop
eigenvalues ill-conditioned enough to flip the stability verdict; modes
beyond 1e6 omega0 are residualised (:mod:`hinfdesign.synthesis.parasitic`)
and the controller returned is the one certified. A controller that does not
stabilise the exact loop raises :class:`SolverError`; it is never returned.
"""

from __future__ import annotations

import multiprocessing
import time
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError, SolverError
from hinfdesign.synthesis.assumptions import require_hinf_assumptions
from hinfdesign.synthesis.generalized_plant import StateSpaceMatrices, generalized_plant, undo_loop_shift
from hinfdesign.synthesis.parasitic import PARASITIC_CUTOFF, residualize_fast_modes
from hinfdesign.synthesis.problem import MixedSensitivityProblem
from hinfdesign.synthesis.result import SynthesisResult, finish_result
from hinfdesign.validation import require_positive

__all__ = ["riccati_synthesis", "riccati_controller", "RiccatiDesign", "DEFAULT_EPSILON", "DEFAULT_RHO"]

DEFAULT_EPSILON = 1e-3
DEFAULT_RHO = 1e-3
# D12 (scaled) counts as full rank above this; then no rho u is appended by default.
_D12_RANK_TOL = 1e-12


def _child(matrices, queue) -> None:  # runs in the subprocess
    try:
        import control as ctl
        system = ctl.ss(*matrices)
        k, _, gamma, _ = ctl.hinfsyn(system, 1, 1)
        queue.put(("ok", [np.asarray(m, dtype=float) for m in (k.A, k.B, k.C, k.D)], float(gamma)))
    except Exception as exc:  # reported to the parent as a SolverError
        queue.put(("error", f"{type(exc).__name__}: {exc}", None))


def _hinfsyn_with_time_limit(system: control.StateSpace, timeout: float):
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    matrices = [np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D)]
    process = context.Process(target=_child, args=(matrices, queue), daemon=True)
    process.start()
    try:
        status, payload, gamma = queue.get(timeout=timeout)
    except Exception:
        process.terminate()
        process.join(1.0)
        if process.exitcode not in (None, 0) and process.exitcode > 0:
            raise SolverError(f"control.hinfsyn crashed (exit code {process.exitcode}); change epsilon or rho",
                              solver="control.hinfsyn", status="crashed") from None
        raise SolverError(f"control.hinfsyn did not answer within {timeout:g} s; increase epsilon or rho, "
                          "or the timeout", solver="control.hinfsyn", status="timeout") from None
    process.join(1.0)
    if status != "ok":
        raise SolverError(f"control.hinfsyn failed on the regularised problem: {payload}; increase epsilon or rho",
                          solver="control.hinfsyn", status="error")
    return payload, gamma


@dataclass(frozen=True)
class RiccatiDesign:
    """hinfsyn's controller (physical units, not yet certified) and what produced it.

    ``solver_gamma`` is hinfsyn's level on the regularised problem, ``rho`` the penalty used.
    """

    controller: control.StateSpace
    solver_gamma: float
    solve_seconds: float
    epsilon: float
    rho: float
    omega0: float
    loop_shift_d22: float
    notes: tuple

    def __repr__(self) -> str:
        return (f"RiccatiDesign(order={self.controller.nstates}, solver_gamma={self.solver_gamma:.6g}, "
                f"rho={self.rho:g})")


def _validated(timeout, rho):
    timeout = require_positive("timeout", timeout)
    if not np.isfinite(timeout):
        raise InvalidArgumentError("timeout", timeout, "a finite number of seconds")
    return timeout, (None if rho is None else require_positive("rho", rho))


def riccati_controller(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON,
                       rho: float | None = None, timeout: float = 30.0) -> RiccatiDesign:
    """hinfsyn's controller on the regularised problem (module docstring), without certificate or reduction.

    The warm start of :mod:`hinfdesign.synthesis.youla.starts` needs only this; the options
    are those of :func:`riccati_synthesis`.

    Raises
    ------
    InvalidArgumentError
        If the regularised problem still violates an assumption (named, with the fix).
    SolverError
        On timeout, crash or an exception of hinfsyn.
    """
    timeout, rho = _validated(timeout, rho)
    if rho is None:
        plant = generalized_plant(problem, epsilon=epsilon, shift_plant=True)
        penalties = [0.0, DEFAULT_RHO] if np.max(np.abs(plant.d12), initial=0.0) > _D12_RANK_TOL else [DEFAULT_RHO]
    else:
        penalties = [rho]
    for penalty in penalties:
        try:
            # without the penalty, hinfsyn (SB10AD) judges the assumptions itself; its controller is
            # certified either way
            return _solve(problem, epsilon=epsilon, rho=penalty, timeout=timeout, check=penalty > 0.0)
        except (InvalidArgumentError, SolverError):
            # without the penalty, SB10AD or the loop shift's well-posedness can fail where z = rho u
            # restores it
            if penalty == penalties[-1]:
                raise
    raise AssertionError("unreachable: the last penalty raises or returns")


def riccati_synthesis(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON, rho: float | None = None,
                      timeout: float = 30.0, reduction_rtol: float = 1e-4) -> SynthesisResult:
    """control.hinfsyn on the regularised problem (module docstring), certified on the exact one.

    Parameters
    ----------
    epsilon : float
        Shift of every imaginary-axis pole (plant and weights), relative to omega0.
    rho : float, optional
        Control penalty z = rho u on the scaled control (D12 full rank). By default none when
        D12 already has full rank (a biproper W2, or W3 on a biproper plant), else 1e-3: a
        penalty the problem does not ask for moves the optimum (three times the optimum on a
        lightly damped S/KS problem whose scaled D12 is small).
    timeout : float
        Seconds allowed for hinfsyn in its subprocess.

    Raises
    ------
    InvalidArgumentError
        If the regularised problem still violates an assumption of
        :mod:`hinfdesign.synthesis.assumptions` (named, with the fix).
    SolverError
        On timeout, crash or an exception of hinfsyn, or when its controller does not
        stabilise the exact (unregularised) loop.
    """
    design = riccati_controller(problem, epsilon=epsilon, rho=rho, timeout=timeout)
    result = finish_result(method="riccati", problem=problem, controller=design.controller,
                           solver="control.hinfsyn", solver_status="ok", solver_gamma=design.solver_gamma,
                           solve_seconds=design.solve_seconds,
                           options={"epsilon": epsilon, "rho": design.rho, "timeout": timeout,
                                    "omega0": design.omega0, "loop_shift_d22": design.loop_shift_d22},
                           notes=list(design.notes), reduction_rtol=reduction_rtol)
    if not result.closed_loop_stable:
        worst = float(np.max(result.certificate.closed_loop_poles.real))
        raise SolverError(f"control.hinfsyn's controller (gamma {design.solver_gamma:.6g} on the regularised "
                          f"problem) does not stabilise the exact loop (closed-loop pole with Re = {worst:.3g} "
                          "rad/s); change epsilon or rho", solver="control.hinfsyn", status="unstable closed loop")
    return result


def _solve(problem, *, epsilon: float, rho: float, timeout: float, check: bool = True) -> RiccatiDesign:
    plant = generalized_plant(problem, epsilon=epsilon, shift_plant=True, rho=rho, balanced_plant=True)
    shifted = plant.loop_shifted()
    if check:
        require_hinf_assumptions(shifted.state_space())
    t0 = time.perf_counter()
    (ak, bk, ck, dk), gamma = _hinfsyn_with_time_limit(shifted.state_space(), timeout)
    solve_seconds = time.perf_counter() - t0
    k = undo_loop_shift(StateSpaceMatrices(a=ak, b=bk, c=ck, d=dk), plant.d22)
    ak, bk, ck, dk = residualize_fast_modes(k.a, k.b, k.c, k.d, cutoff=PARASITIC_CUTOFF)
    notes = []
    if ak.shape[0] < k.a.shape[0]:
        notes.append(f"{k.a.shape[0] - ak.shape[0]} parasitic mode(s) of hinfsyn's controller beyond "
                     f"{PARASITIC_CUTOFF:g} omega0 residualised")
    w0, g0 = plant.omega0, plant.gain0
    return RiccatiDesign(controller=control.ss(ak * w0, bk * w0, ck / g0, dk / g0), solver_gamma=gamma,
                         solve_seconds=solve_seconds, epsilon=epsilon, rho=rho, omega0=w0,
                         loop_shift_d22=float(plant.d22[0, 0]), notes=tuple(notes))
