"""Section: numerical H-infinity synthesis against the closed form (Section 4.2, Eqs. 19-22).

Youla (exact problem), LMI (epsilon-shifted weight) and Riccati (regularised
peer) designs, each certified on the exact problem by
:func:`hinfdesign.synthesis.result.certify`, converge (or not) to gamma* of Eq. 21.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from hinfdesign.paper.analytic import lead_controller
from hinfdesign.paper.weights import weight_at_infinity
from hinfdesign.errors import JointDesignError
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.numerics.norms import frequency_response

from studies.study.figures import new_figure, save_figure
from studies.study.claims import PAPER_CLAIMS
from studies.study.report_model import Claim, Paragraph, SectionResult, Table

__all__ = ["run", "TITLE"]

TITLE = "Numerical H-infinity synthesis (Section 4.2)"

#: The claim's tolerances: Youla within 1e-6 of gamma*, its reduced controller within 1e-3 of Eq. 22.
GAMMA_RTOL = 1e-6
CONTROLLER_RTOL = 1e-3
# The Riccati peer runs in a subprocess with this time limit (it can hang on this problem).
_RICCATI_TIMEOUT_S = 20.0


def run(config, context) -> SectionResult:
    """Run this section: the numerical H-infinity synthesis against the closed form (Section 4.2) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    from hinfdesign.synthesis.registry import synthesize

    settings = config.synthesis
    omega_a, inertia = settings.omega_a, config.inertia.estimate
    b = settings.b_ratio * omega_a
    problem = paper_problem(omega_a=omega_a, b=b, inertia_est=inertia)
    gamma_star = weight_at_infinity(omega_a, b)
    pole = settings.laguerre_pole or None
    sizes = settings.basis_sizes
    rows, youla = [], []
    for size in sizes:
        context.note(f"youla N = {size}")
        result, seconds = _timed(synthesize, problem, method="youla", basis_size=size, basis_pole=pole)
        youla.append(result)
        rows.append(("youla-socp", f"N = {size}", result.gamma / gamma_star - 1, result.order, result.reduced.order,
                     result.closed_loop_stable, seconds))
    lmi = []
    for eps in settings.epsilons:
        context.note(f"lmi epsilon = {eps:g}")
        try:
            result, seconds = _timed(synthesize, problem, method="lmi", epsilon=eps)
            lmi.append((eps, result))
            rows.append(("lmi", f"epsilon = {eps:g}", result.gamma / gamma_star - 1, result.order,
                         result.reduced.order, result.closed_loop_stable, seconds))
        except JointDesignError as exc:
            rows.append(("lmi", f"epsilon = {eps:g}", f"failed: {exc}", "", "", "", ""))
    riccati = []
    if settings.riccati:
        # (epsilon = rho = 0.1 can take control.hinfsyn tens of seconds: peers.md; not in the paper run)
        for eps, rho in ((1e-2, 1e-2), (1e-3, 1e-3)):
            context.note(f"riccati epsilon = rho = {eps:g}")
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    result, seconds = _timed(synthesize, problem, method="riccati", epsilon=eps, rho=rho,
                                             timeout=_RICCATI_TIMEOUT_S)
                riccati.append((eps, result))
                rows.append(("riccati (control.hinfsyn)", f"epsilon = rho = {eps:g}", result.gamma / gamma_star - 1,
                             result.order, result.reduced.order, result.closed_loop_stable, seconds))
            except JointDesignError as exc:
                rows.append(("riccati (control.hinfsyn)", f"epsilon = rho = {eps:g}", f"failed: {exc}", "", "", "",
                             ""))
    best = min(youla, key=lambda r: r.gamma)
    if math.isclose(settings.b_ratio, 3.0, rel_tol=1e-12):
        claim = _claim(best, gamma_star, omega_a, inertia, b)
    else:
        claim = PAPER_CLAIMS["synthesis_matches_lead"].not_evaluated(
            f"synthesis.b_ratio = {settings.b_ratio:g}: Eqs. 21-22 hold for b = 3 omega_a only (the table gives "
            f"the certified gamma for b = {b:g})")
    table = Table(headers=("method", "setting", "gamma/gamma* - 1 (certified)", "order", "reduced order",
                           "closed loop stable", "seconds"), rows=tuple(rows),
                  caption=f"Convergence on the problem of Eqs. 19-20 (omega_a = {omega_a:g}, b = {b:g}, "
                          f"I_hat = {inertia:g}); gamma* = {gamma_star:.6g}")
    figure = _figure(context, sizes, youla, lmi, riccati, gamma_star)
    text = Paragraph("Every gamma is the weighted-sensitivity norm of the returned controller on the exact, "
                     "unregularised problem, computed by a Hamiltonian test and a dense grid independently of the "
                     "solver; the solver's own gamma is never reported as achieved.")
    # Rows without their last column (seconds): results.json must not depend on the machine's speed.
    data = {"gamma_star": gamma_star, "rows": [list(r[:-1]) for r in rows], "best_youla": best.to_dict()}
    return SectionResult(name="synthesis", title=TITLE,
                         blocks=(text, table, figure), claims=(claim,), data=data)


def _timed(function, *args, **kwargs):
    """``function(*args, **kwargs)`` and its wall-clock time in seconds."""
    started = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - started


def _claim(best, gamma_star, omega_a, inertia, b) -> Claim:
    excess = best.gamma / gamma_star - 1
    omega = np.geomspace(omega_a / 100, omega_a * 100, 400)
    reduced = frequency_response(best.reduced.system, omega)[:, 0, 0]
    lead = frequency_response(lead_controller(omega_a, inertia), omega)[:, 0, 0]
    mismatch = float(np.max(np.abs(reduced - lead) / np.abs(lead)))
    holds = best.closed_loop_stable and abs(excess) <= GAMMA_RTOL and mismatch <= CONTROLLER_RTOL
    return PAPER_CLAIMS["synthesis_matches_lead"].judged(
        measured={"gamma_star": gamma_star, "youla_gamma": best.gamma, "relative_excess": excess,
                  "youla_order": best.order, "reduced_order": best.reduced.order,
                  "reduced_vs_eq22_max_rel_error": mismatch, "b": b},
        holds=holds,
        reason=f"numerical Youla optimum gamma = {best.gamma:.10g} is {excess:.2g} relative above gamma*; its "
               f"reduced order-{best.reduced.order} controller matches Eq. 22 to {mismatch:.2g} relative from "
               f"{omega_a / 100:g} to {omega_a * 100:g} rad/s")


def _figure(context, sizes, youla, lmi, riccati, gamma_star):
    fig, axes = new_figure(1, 2, width=11.0, height=4.2)
    excess = np.array([max(r.gamma / gamma_star - 1, 1e-16) for r in youla])
    axes[0, 0].loglog(sizes, excess, "o-", label="Youla SOCP (exact problem)")
    axes[0, 0].axhline(GAMMA_RTOL, color="0.5", ls=":", label="1e-6 target")
    axes[0, 0].set_xticks(list(sizes), [str(n) for n in sizes])
    axes[0, 0].minorticks_off()
    axes[0, 0].set_xlabel("Laguerre basis size N")
    axes[0, 0].set_ylabel("gamma/gamma* - 1 (certified)")
    axes[0, 0].set_title("Youla convergence")
    axes[0, 0].legend()
    eps_l = np.array([e for e, _ in lmi]) if lmi else np.zeros(0)
    ex_l = np.array([r.gamma / gamma_star - 1 if r.closed_loop_stable else math.nan for _, r in lmi])
    eps_r = np.array([e for e, _ in riccati]) if riccati else np.zeros(0)
    ex_r = np.array([r.gamma / gamma_star - 1 if r.closed_loop_stable else math.nan for _, r in riccati])
    if eps_l.size:
        axes[0, 1].loglog(eps_l, ex_l, "s-", label="LMI (Gahinet-Apkarian), shifted weight")
    if eps_r.size:
        axes[0, 1].loglog(eps_r, ex_r, "^-", label="Riccati (control.hinfsyn), rho = epsilon")
    axes[0, 1].axhline(max(excess.min(), 1e-16), color="C0", ls="--", label="best Youla")
    axes[0, 1].set_xlabel("regularisation epsilon")
    axes[0, 1].set_ylabel("gamma/gamma* - 1 on the exact problem")
    axes[0, 1].set_title("Regularised methods (unstable points omitted)")
    axes[0, 1].legend(fontsize=7)
    return save_figure(fig, context.out_dir, "synthesis_convergence",
                       "Synthesis convergence: certified gamma/gamma* - 1 against basis size and regularisation",
                       {"basis_size": np.asarray(sizes), "youla_excess": excess, "lmi_epsilon": eps_l,
                        "lmi_excess": ex_l, "riccati_epsilon": eps_r, "riccati_excess": ex_r})
