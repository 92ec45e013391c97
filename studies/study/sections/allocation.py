"""Section: force allocation over the angle range (paper Section 3, Eqs. 8-10 and Sec. 3.3)."""

from __future__ import annotations

import math

import numpy as np

from allocation import allocate
from allocation.closed_forms import (blended_forces, min_inf_norm_forces, min_two_norm_forces, preload_direction,
                                     two_norm_with_preload)

from studies.study.figures import new_figure, save_figure
from studies.study.claims import PAPER_CLAIMS
from studies.study.report_model import Claim, Paragraph, SectionResult, Table
from studies.study.sections.kinematics import geometry_from_config

__all__ = ["run", "TITLE"]

TITLE = "Force allocation (Section 3)"

# Closed forms are a few flops: round-off relative to the force scale.
_ROUND_OFF = 1e-12
# Agreement of the exact fast allocator with the Clarabel reference (interior point, ~1e-8 accurate).
_REFERENCE_RTOL = 1e-6


def run(config, context) -> SectionResult:
    """Run this section: the allocation claims of Section 3 (Eqs. 8-10) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    settings = config.allocation
    geometry = geometry_from_config(config)
    lo, hi = geometry.angle_range
    margin = 0.02 * (hi - lo)
    gamma = np.linspace(lo + margin, hi - margin, settings.angles)
    jac = geometry.jacobian(gamma)
    tau = np.full(gamma.shape, settings.torque_Nm)
    normal = preload_direction(jac)
    f2 = min_two_norm_forces(jac, tau)
    finf = min_inf_norm_forces(jac, tau)
    fpre = two_norm_with_preload(jac, tau, settings.preload_N)
    fblend = blended_forces(jac, tau, settings.blend)
    scale = float(np.max(np.abs(f2)))

    internal_two = float(np.max(np.abs(np.sum(f2 * normal, axis=-1)))) / scale
    internal_inf = float(np.max(np.abs(np.sum(finf * normal, axis=-1)))) / scale
    torque_errors = {name: float(np.max(np.abs(np.sum(jac * f, axis=-1) - tau))) / settings.torque_Nm
                     for name, f in (("two-norm", f2), ("inf-norm", finf), ("preload", fpre), ("blend", fblend))}
    equal = float(np.max(np.abs(np.abs(finf[:, 0]) - np.abs(finf[:, 1])))) / scale
    max_inf, max_two = np.max(np.abs(finf), axis=-1), np.max(np.abs(f2), axis=-1)
    inf_not_larger = bool(np.all(max_inf <= max_two * (1 + _ROUND_OFF)))
    capacity_formula = settings.force_limit_N * np.sum(np.abs(jac), axis=-1)
    capacity_two = settings.force_limit_N * np.sum(jac**2, axis=-1) / np.max(np.abs(jac), axis=-1)
    nullspace = float(np.max(np.abs(np.sum(jac * normal, axis=-1)) / np.linalg.norm(jac, axis=-1)))
    unit = float(np.max(np.abs(np.linalg.norm(normal, axis=-1) - 1.0)))

    limited = _limited_allocation(jac, capacity_formula, settings.force_limit_N)
    claims = [
        PAPER_CLAIMS["two_norm_no_internal_force"].judged(
              measured={"max_internal_force_over_max_force": internal_two,
                        "same_for_inf_norm": internal_inf, "max_torque_error_rel": torque_errors["two-norm"]},
              holds=internal_two <= _ROUND_OFF and torque_errors["two-norm"] <= _ROUND_OFF,
              reason=f"|n^T f| / max|f| <= {internal_two:.2g} for Eq. 8 (against {internal_inf:.2g} for Eq. 9) "
                     f"over {gamma.size} angles"),
        _inf_norm_claim(equal, inf_not_larger, capacity_formula, capacity_two, limited, torque_errors),
        PAPER_CLAIMS["preload_nullspace"].judged(
              measured={"max_abs_Jt_n_over_norm_J": nullspace, "max_unit_length_error": unit,
                        "max_torque_error_with_preload_rel": torque_errors["preload"]},
              holds=nullspace <= _ROUND_OFF and unit <= _ROUND_OFF and torque_errors["preload"] <= _ROUND_OFF,
              reason=f"|J^T n| / |J| <= {nullspace:.2g}, ||n|| - 1 <= {unit:.2g}, torque unchanged to "
                     f"{torque_errors['preload']:.2g} relative with F_pl = {settings.preload_N:g} N"),
    ]

    bounded = _bounded_forces(jac, capacity_formula, settings)
    fig, axes = new_figure(1, 3, width=16.0, height=4.4)
    deg = np.degrees(gamma)
    ax = axes[0, 0]
    for f, label, style in ((f2, "2-norm (Eq. 8)", "-"), (finf, "inf-norm (Eq. 9)", "--"),
                            (fpre, f"2-norm + preload {settings.preload_N:g} N", ":"),
                            (fblend, f"blend {settings.blend:g} (Sec. 3.3)", "-.")):
        ax.plot(deg, f[:, 0], style, color="C0")
        ax.plot(deg, f[:, 1], style, color="C1")
        ax.plot([], [], style, color="k", label=label)
    ax.set_xlabel("joint angle gamma (deg)")
    ax.set_ylabel("actuator force (N): f1 blue, f2 orange")
    ax.set_title(f"Forces for tau = {settings.torque_Nm:g} N m, no limits")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    ax.plot(deg, capacity_formula, label="inf-norm capacity fmax(|j1| + |j2|)")
    ax.plot(deg, capacity_two, label="2-norm capacity (Eq. 8 scaled to fmax)")
    ax.plot(deg, limited["achieved"], "k:", label="QP with limits, demand 1.2x capacity: achieved")
    ax.set_xlabel("joint angle gamma (deg)")
    ax.set_ylabel("torque (N m)")
    ax.set_title(f"Torque capacity with |f_i| <= {settings.force_limit_N:g} N")
    ax.legend(fontsize=7)
    ax = axes[0, 2]
    for key, style, label in (("within", "-", f"tau = {settings.torque_Nm:g} N m"),
                              ("beyond", "--", "tau = 1.2x inf-norm capacity (saturated)")):
        ax.plot(deg, bounded[key][:, 0], style, color="C0")
        ax.plot(deg, bounded[key][:, 1], style, color="C1")
        ax.plot([], [], style, color="k", label=label)
    ax.axhline(settings.force_limit_N, color="0.5", lw=0.8)
    ax.axhline(-settings.force_limit_N, color="0.5", lw=0.8)
    ax.set_xlabel("joint angle gamma (deg)")
    ax.set_ylabel("actuator force (N): f1 blue, f2 orange")
    ax.set_title(f"QP: |f_i| <= {settings.force_limit_N:g} N, preload >= {settings.preload_N:g} N")
    ax.legend(fontsize=7)
    columns = {"gamma_rad": gamma, "f1_two_norm_N": f2[:, 0], "f2_two_norm_N": f2[:, 1],
               "f1_inf_norm_N": finf[:, 0], "f2_inf_norm_N": finf[:, 1], "f1_preload_N": fpre[:, 0],
               "f2_preload_N": fpre[:, 1], "f1_blend_N": fblend[:, 0], "f2_blend_N": fblend[:, 1],
               "capacity_inf_norm_Nm": capacity_formula, "capacity_two_norm_Nm": capacity_two}
    columns["achieved_with_limits_Nm"] = limited["achieved"]
    for key in ("within", "beyond"):
        columns[f"f1_qp_{key}_N"], columns[f"f2_qp_{key}_N"] = bounded[key][:, 0], bounded[key][:, 1]
    figure = save_figure(fig, context.out_dir, "allocation",
                         "Actuator forces of each allocator over the angle range, and torque capacity under limits",
                         columns)
    table = Table(headers=("allocator", "max |f| (N)", "max internal force (N)", "max torque error (N m)"),
                  rows=tuple((name, float(np.max(np.abs(f))), float(np.max(np.abs(np.sum(f * normal, axis=-1)))),
                              torque_errors[name] * settings.torque_Nm)
                             for name, f in (("two-norm", f2), ("inf-norm", finf), ("preload", fpre),
                                             ("blend", fblend))),
                  caption=f"Closed-form allocations for tau = {settings.torque_Nm:g} N m over {gamma.size} angles")
    text = Paragraph("The 2-norm solution (Eq. 8) carries no internal force; the inf-norm solution (Eq. 9) equalises "
                     "the force magnitudes and so extends the torque capacity under actuator limits; the preload "
                     "direction (Eq. 10, reading in allocation/closed_forms.py) adds internal force only.")
    data = {"internal_force_two_norm_rel": internal_two, "internal_force_inf_norm_rel": internal_inf,
            "torque_errors_rel": torque_errors, "capacity_inf_norm_min_Nm": float(capacity_formula.min()),
            "capacity_inf_norm_max_Nm": float(capacity_formula.max())}
    data["limited"] = {k: v for k, v in limited.items() if k != "achieved"}
    return SectionResult(name="allocation", title=TITLE, blocks=(text, table, figure),
                         claims=tuple(claims), data=data)


def _limited_allocation(jac, capacity, fmax):
    """Demand 1.2x the inf-norm capacity with |f| <= fmax: the limited allocator must saturate at the capacity."""
    demand = 1.2 * capacity
    result = allocate(jac, demand, batch=True, norm="inf", fmin=-fmax, fmax=fmax)
    achieved = np.asarray(result.torque, dtype=float).reshape(capacity.shape)
    # The Clarabel reference on every 10th angle certifies the fast answer independently.
    sub = slice(None, None, max(10, math.ceil(capacity.size / 100)))  # at most 100 reference solves
    reference = allocate(jac[sub], demand[sub], batch=True, norm="inf", fmin=-fmax, fmax=fmax, method="cvxpy")
    reference_torque = np.asarray(reference.torque, dtype=float).reshape(capacity[sub].shape)
    return {"achieved": achieved, "method": str(np.atleast_1d(result.method)[0]),
            "all_saturated": bool(np.all(result.saturated)),
            "max_capacity_rel_error": float(np.max(np.abs(achieved - capacity) / capacity)),
            "max_reference_rel_error": float(np.max(np.abs(reference_torque - capacity[sub]) / capacity[sub])),
            "max_force_over_limit": float(np.max(np.abs(result.forces)) / fmax)}


def _bounded_forces(jac, capacity, settings):
    """Minimum 2-norm forces with box limits and a minimum preload, within and beyond the capacity."""
    limits = {"fmin": -settings.force_limit_N, "fmax": settings.force_limit_N, "preload": settings.preload_N}
    within = allocate(jac, np.full(capacity.shape, settings.torque_Nm), batch=True, **limits)
    beyond = allocate(jac, 1.2 * capacity, batch=True, **limits)
    return {"within": np.asarray(within.forces), "beyond": np.asarray(beyond.forces)}


def _inf_norm_claim(equal, inf_not_larger, capacity_formula, capacity_two, limited, torque_errors) -> Claim:
    gain = float(np.min(capacity_formula / capacity_two))
    measured = {"max_magnitude_difference_rel": equal, "inf_norm_max_force_never_above_two_norm": inf_not_larger,
                "min_capacity_gain_over_two_norm": gain, "max_torque_error_rel": torque_errors["inf-norm"]}
    holds = equal <= _ROUND_OFF and inf_not_larger and torque_errors["inf-norm"] <= _ROUND_OFF and gain >= 1.0
    reason = (f"||f1| - |f2|| / max|f| <= {equal:.2g}; max|f| never above the 2-norm solution's; capacity "
              f"fmax(|j1| + |j2|) is {gain:.3g}x or more the 2-norm allocator's")
    measured["limited_solver"] = limited["method"]
    measured["limited_capacity_rel_error"] = limited["max_capacity_rel_error"]
    measured["clarabel_reference_capacity_rel_error"] = limited["max_reference_rel_error"]
    ok = limited["all_saturated"] and limited["max_capacity_rel_error"] <= _REFERENCE_RTOL \
        and limited["max_reference_rel_error"] <= _REFERENCE_RTOL and limited["max_force_over_limit"] <= 1 + 1e-9
    holds = holds and ok
    reason += (f"; with a demand of 1.2x that capacity the limited allocator ({limited['method']}) saturates "
               f"at it to {limited['max_capacity_rel_error']:.2g} relative, the Clarabel LP reference to "
               f"{limited['max_reference_rel_error']:.2g}")
    return PAPER_CLAIMS["inf_norm_equal_forces"].judged(measured=measured, holds=holds, reason=reason)
