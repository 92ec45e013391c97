"""Section: margins, Figure 4 and Bode plots of the three loops (paper Sections 4.1-4.2)."""

from __future__ import annotations

import math

import numpy as np

from hinfdesign.analysis import analyze_loop, loop_response

from studies.study.figures import new_figure, save_figure
from studies.study.claims import PAPER_CLAIMS, missing_roles
from studies.study.report_model import Claim, Paragraph, SectionResult, Table

__all__ = ["run", "TITLE", "PID_GAIN_MARGIN_DB", "PID_PHASE_MARGIN_DEG"]

TITLE = "Loop analysis (Section 4)"

#: Section 4.1: "The gain margin obtained with this PID controller is about -18dB ... The phase margin is 70 deg".
PID_GAIN_MARGIN_DB = -18.0
PID_PHASE_MARGIN_DEG = 70.0
# "about": within 1 dB and 2 degrees of the printed figures.
_ABOUT_DB = 1.0
_ABOUT_DEG = 2.0
# Section 4.2: "a little more than 50 deg": read as (50, 55].
_HINF_PM_RANGE = (50.0, 55.0)


def run(config, context) -> SectionResult:
    """Run this section: margins, Figure 4 and the Bode plots of the three loops (Sections 4.1-4.2) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    controllers = context.controllers
    analyses = {name: analyze_loop(c, inertia=config.inertia.nominal) for name, c in controllers.items()}
    table = Table(
        headers=("controller", "phase margin (deg)", "crossover (rad/s)", "upper gain margin (dB)",
                 "lower gain margin (dB)", "peak |S|", "peak |T|", "stable I/I_hat"),
        rows=tuple((n, a.phase_margin_deg, a.crossover_rad_s, a.gain_margin_db, a.gain_margin_lower_db,
                    a.peak_sensitivity, a.peak_complementary,
                    "; ".join(f"({lo:.4g}, {hi:.4g})" for lo, hi in a.stable_inertia_ratios))
                   for n, a in analyses.items()),
        caption=f"Exact loop margins at I = {config.inertia.nominal:g}, I_hat = {config.inertia.estimate:g}")
    omega = np.geomspace(0.1, 1000.0, 600)
    responses = {n: loop_response(c, config.inertia.nominal, omega) for n, c in controllers.items()}

    fig, axes = new_figure(1, 1, width=7.0, height=4.5)
    ax = axes[0, 0]
    for name, resp in responses.items():
        ax.loglog(omega, np.abs(resp.sensitivity), label=name)
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel("|S(j omega)|")
    ax.set_title("Sensitivity magnitudes (Figure 4)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig4 = save_figure(fig, context.out_dir, "figure4_sensitivity", "Sensitivity magnitudes |S| (Figure 4)",
                       {"omega_rad_s": omega, **{f"abs_S_{n}": np.abs(r.sensitivity) for n, r in responses.items()}})
    phases = {n: _phase_deg(r.loop) for n, r in responses.items()}
    fig, axes = new_figure(2, 1, width=7.0, height=6.0, sharex=True)
    for name, resp in responses.items():
        axes[0, 0].loglog(omega, np.abs(resp.loop), label=name)
        axes[1, 0].semilogx(omega, phases[name], label=name)
    axes[0, 0].axhline(1.0, color="0.5", lw=0.8)
    axes[1, 0].axhline(-180.0, color="0.5", lw=0.8)
    axes[0, 0].set_ylabel("|L(j omega)|")
    axes[1, 0].set_ylabel("arg L (deg)")
    axes[1, 0].set_xlabel("frequency (rad/s)")
    axes[0, 0].set_title("Loop Bode plots, L = C/(I s^2)")
    axes[0, 0].legend()
    bode = save_figure(fig, context.out_dir, "bode_loops", "Bode plots of the loops",
                       {"omega_rad_s": omega,
                        **{f"abs_L_{n}": np.abs(r.loop) for n, r in responses.items()},
                        **{f"arg_L_deg_{n}": phases[n] for n in responses}})
    claims = _claims(analyses, responses, omega, context.roles)
    extra, data = (), {n: a.to_dict() for n, a in analyses.items()}
    if config.plant.expression:
        extra, data["study_plant"] = _study_plant(config.plant.expression, controllers)
    text = Paragraph("Margins are exact: gain margins from the imaginary-axis crossings of the characteristic "
                     "polynomial, phase margins at the exact crossovers, peaks certified by a Hamiltonian test "
                     "(hinfdesign/analysis.py, hinfdesign/norms.py).")
    return SectionResult(name="loops", title=TITLE, blocks=(text, table, fig4, bode, *extra),
                         claims=claims, data=data)


def _study_plant(expression: str, controllers) -> tuple[tuple, dict]:
    """Every controller's exact margins on the study's ``[plant]`` (hinfdesign.plant_loop)."""
    from hinfdesign.plant_loop import analyze_plant_loop
    from hinfdesign.synthesis.tf_expression import parse_tf

    plant = parse_tf(expression)
    analyses = {n: analyze_plant_loop(plant, c.feedback) for n, c in controllers.items()}
    table = Table(headers=("controller", "stable", "phase margin (deg)", "crossover (rad/s)",
                           "upper gain margin (dB)", "lower gain margin (dB)", "peak |S|", "peak |T|"),
                  rows=tuple((n, a.stable, a.phase_margin_deg, a.crossover_rad_s, a.gain_margin_db,
                              a.gain_margin_lower_db, a.peak_sensitivity, a.peak_complementary)
                             for n, a in analyses.items()),
                  caption=f"Exact loop margins on the study's plant G(s) = {expression}")
    return (table,), {"expression": expression, "loops": {n: a.to_dict() for n, a in analyses.items()}}


def _phase_deg(loop: np.ndarray) -> np.ndarray:
    """arg L in degrees, unwrapped along the grid, on the branch where the phase at the crossover lies in
    [-360, 0): the branch the phase margin is read on (PM = 180 + arg L(j w_c)), so a loop with an integrator
    is drawn from -270 deg, not +90."""
    phase = np.degrees(np.unwrap(np.angle(loop)))
    crossover = int(np.argmin(np.abs(np.log(np.abs(loop)))))
    return phase - 360.0 * math.floor((phase[crossover] + 360.0) / 360.0)


def _claims(analyses, responses, omega, roles: dict[str, str]) -> tuple[Claim, ...]:
    """The claims of Section 4 on the controllers holding their roles (:mod:`studies.study.claims`)."""
    judges = {"pid_margins": _pid_margins, "hinf_margins": _hinf_margins, "figure4_ordering": _figure4_ordering,
              "hinf_robust_to_inertia": _robust_to_inertia}
    claims = []
    for claim_id, judge in judges.items():
        spec = PAPER_CLAIMS[claim_id]
        lacking = missing_roles(spec, roles)
        claims.append(spec.not_evaluated(lacking) if lacking else
                      judge(spec, {r: roles[r] for r in spec.roles}, analyses, responses, omega))
    return tuple(claims)


def _pid_margins(spec, names, analyses, responses, omega) -> Claim:
    name = names["servo"]
    pid = analyses[name]
    ok = (abs(pid.gain_margin_lower_db - PID_GAIN_MARGIN_DB) <= _ABOUT_DB
          and abs(pid.phase_margin_deg - PID_PHASE_MARGIN_DEG) <= _ABOUT_DEG and pid.gain_margin == math.inf)
    return spec.judged(
        measured={"controller": name, "gain_margin_lower_db": pid.gain_margin_lower_db,
                  "gain_margin_upper_db": pid.gain_margin_db, "phase_margin_deg": pid.phase_margin_deg},
        holds=ok, reason=f"{name}: lower gain margin {pid.gain_margin_lower_db:.2f} dB (upper "
                         f"{pid.gain_margin_db:.3g} dB), phase margin {pid.phase_margin_deg:.2f} deg")


def _hinf_margins(spec, names, analyses, responses, omega) -> Claim:
    name = names["h-infinity"]
    hinf = analyses[name]
    ok = _HINF_PM_RANGE[0] < hinf.phase_margin_deg <= _HINF_PM_RANGE[1] and hinf.gain_margin == math.inf \
        and hinf.gain_margin_lower == 0.0
    # Eq. 22 on the inertia it was designed for (I = I_hat) crosses over at omega_a with a phase margin of
    # exactly atan(4/3) (Sec. 4.2); a true inertia other than the estimate moves both.
    exact = math.isclose(hinf.phase_margin_deg, math.degrees(math.atan(4.0 / 3.0)), rel_tol=1e-9)
    where = (f"= atan(4/3) at crossover {hinf.crossover_rad_s:.4g} rad/s (Eq. 22 with I = I_hat)"
             if exact else f"at crossover {hinf.crossover_rad_s:.4g} rad/s (I = {hinf.inertia:g} against "
                           f"I_hat = {hinf.inertia_est:g})")
    return spec.judged(
        measured={"controller": name, "phase_margin_deg": hinf.phase_margin_deg,
                  "gain_margin_upper_db": hinf.gain_margin_db, "gain_margin_lower_db": hinf.gain_margin_lower_db,
                  "crossover_rad_s": hinf.crossover_rad_s},
        holds=ok, reason=f"{name}: phase margin {hinf.phase_margin_deg:.3f} deg {where}; stable for every gain "
                         f"factor in ({hinf.gain_margin_lower:g}, {hinf.gain_margin:g})")


def _figure4_ordering(spec, names, analyses, responses, omega) -> Claim:
    hinf_name, pid_name, pd_name = names["h-infinity"], names["servo"], names["baseline"]
    band = omega <= analyses[hinf_name].crossover_rad_s
    if not np.any(band):
        return spec.not_evaluated(f"{hinf_name}'s crossover {analyses[hinf_name].crossover_rad_s:.4g} rad/s is "
                                  f"below the plotted band from {omega[0]:g} rad/s")
    mags = {n: np.abs(responses[n].sensitivity[band]) for n in (hinf_name, pid_name, pd_name)}
    largest = bool(np.all(mags[hinf_name] > np.maximum(mags[pid_name], mags[pd_name])))
    ratio_pd = float(np.min(mags[hinf_name] / mags[pd_name]))
    ratio_pid = float(np.min(mags[hinf_name] / mags[pid_name]))
    return spec.judged(
        measured={"controllers": [hinf_name, pid_name, pd_name], "min_ratio_over_baseline": ratio_pd,
                  "min_ratio_over_servo": ratio_pid, "band_rad_s": [float(omega[band][0]), float(omega[band][-1])]},
        holds=largest, reason=f"below {hinf_name}'s crossover |S| of {hinf_name} is at least {ratio_pd:.3g}x that "
                              f"of {pd_name} and {ratio_pid:.3g}x that of {pid_name}")


def _robust_to_inertia(spec, names, analyses, responses, omega) -> Claim:
    hinf_name, pid_name = names["h-infinity"], names["servo"]
    hinf, pid = analyses[hinf_name], analyses[pid_name]
    intervals = hinf.stable_inertia_ratios
    h_lo, h_hi = (intervals[0][0], intervals[-1][1]) if intervals else (math.nan, math.nan)
    p_hi = max(hi for _, hi in pid.stable_inertia_ratios) if pid.stable_inertia_ratios else 0.0
    ok = len(intervals) == 1 and h_lo == 0.0 and h_hi == math.inf and p_hi < math.inf
    return spec.judged(
        measured={"controllers": [hinf_name, pid_name],
                  "h_infinity_stable_ratios": [list(iv) for iv in hinf.stable_inertia_ratios],
                  "servo_stable_ratios": [list(iv) for iv in pid.stable_inertia_ratios]},
        holds=ok, reason=f"exact stable sets of I/I_hat: {hinf_name} "
                         + ("; ".join(f"({lo:g}, {hi:g})" for lo, hi in intervals) or "none")
                         + f", {pid_name} up to {p_hi:.4g}"
                         + (f"; {pid_name} loses stability once I exceeds {p_hi:.3g} I_hat" if p_hi < math.inf
                            else ""))
