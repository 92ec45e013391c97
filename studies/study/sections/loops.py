"""Section: margins, Figure 4 and Bode plots of the three loops (paper Sections 4.1-4.2)."""

from __future__ import annotations

import math

import numpy as np

from hinfdesign.analysis import analyze_loop, loop_response

from studies.study.figures import new_figure, save_figure
from studies.study.report_model import Claim, Paragraph, SectionResult, Table

__all__ = ["run", "PID_GAIN_MARGIN_DB", "PID_PHASE_MARGIN_DEG"]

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
    claims = _claims(analyses, responses, omega, config)
    extra, data = (), {n: a.to_dict() for n, a in analyses.items()}
    if config.plant.expression:
        extra, data["study_plant"] = _study_plant(config.plant.expression, controllers)
    text = Paragraph("Margins are exact: gain margins from the imaginary-axis crossings of the characteristic "
                     "polynomial, phase margins at the exact crossovers, peaks certified by a Hamiltonian test "
                     "(hinfdesign/analysis.py, hinfdesign/norms.py).")
    return SectionResult(name="loops", title="Loop analysis (Section 4)", blocks=(text, table, fig4, bode, *extra),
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


def _claims(analyses, responses, omega, config) -> tuple[Claim, ...]:
    claims = []
    pid, hinf = analyses.get("pid"), analyses.get("hinf")
    if pid is not None:
        ok = (abs(pid.gain_margin_lower_db - PID_GAIN_MARGIN_DB) <= _ABOUT_DB
              and abs(pid.phase_margin_deg - PID_PHASE_MARGIN_DEG) <= _ABOUT_DEG and pid.gain_margin == math.inf)
        claims.append(Claim(
            id="pid_margins", source="Section 4.1",
            statement="The PID's gain margin is about -18 dB (instability when the gain is decreased) and its "
                      "phase margin 70 deg.",
            measured={"gain_margin_lower_db": pid.gain_margin_lower_db, "gain_margin_upper_db": pid.gain_margin_db,
                      "phase_margin_deg": pid.phase_margin_deg},
            holds=ok, reason=f"lower gain margin {pid.gain_margin_lower_db:.2f} dB (no upper limit), phase margin "
                             f"{pid.phase_margin_deg:.2f} deg, from the poles chosen in hinfdesign/paper/servo.py"))
    if hinf is not None:
        ok = _HINF_PM_RANGE[0] < hinf.phase_margin_deg <= _HINF_PM_RANGE[1] and hinf.gain_margin == math.inf \
            and hinf.gain_margin_lower == 0.0
        # Eq. 22 on the inertia it was designed for (I = I_hat) crosses over at omega_a with a phase margin of
        # exactly atan(4/3) (Sec. 4.2); a true inertia other than the estimate moves both.
        exact = math.isclose(hinf.phase_margin_deg, math.degrees(math.atan(4.0 / 3.0)), rel_tol=1e-9)
        where = (f"= atan(4/3) at crossover omega_a = {hinf.crossover_rad_s:.4g} rad/s (Eq. 22 with I = I_hat)"
                 if exact else f"at crossover {hinf.crossover_rad_s:.4g} rad/s (I = {hinf.inertia:g} against "
                               f"I_hat = {hinf.inertia_est:g}: not Eq. 22's atan(4/3) at omega_a)")
        claims.append(Claim(
            id="hinf_margins", source="Section 4.2",
            statement="The H-infinity (lead) loop has a phase margin a little more than 50 deg and an infinite "
                      "gain margin.",
            measured={"phase_margin_deg": hinf.phase_margin_deg, "gain_margin_upper_db": hinf.gain_margin_db,
                      "gain_margin_lower_db": hinf.gain_margin_lower_db, "crossover_rad_s": hinf.crossover_rad_s},
            holds=ok, reason=f"phase margin {hinf.phase_margin_deg:.3f} deg {where}; stable for every gain factor in "
                             f"({hinf.gain_margin_lower:g}, {hinf.gain_margin:g})"))
    if {"hinf", "pid", "pd"} <= responses.keys() and hinf is not None:
        band = omega <= hinf.crossover_rad_s
        mags = {n: np.abs(responses[n].sensitivity[band]) for n in ("hinf", "pid", "pd")}
        largest = bool(np.all(mags["hinf"] > np.maximum(mags["pid"], mags["pd"])))
        ratio_pd = float(np.min(mags["hinf"] / mags["pd"]))
        ratio_pid = float(np.min(mags["hinf"] / mags["pid"]))
        claims.append(Claim(
            id="figure4_ordering", source="Figure 4, Section 4.2",
            statement="The H-infinity-optimal controller yields the largest sensitivity magnitude of the three "
                      "designs (its bandwidth is limited to omega_a = 15 rad/s).",
            measured={"min_ratio_hinf_over_pd": ratio_pd, "min_ratio_hinf_over_pid": ratio_pid,
                      "band_rad_s": [float(omega[band][0]), float(omega[band][-1])]},
            holds=largest, reason=f"below the H-infinity crossover |S_hinf| is at least {ratio_pd:.3g}x |S_pd| and "
                                  f"{ratio_pid:.3g}x |S_pid|"))
    if hinf is not None and pid is not None:
        (h_lo, h_hi), = hinf.stable_inertia_ratios or ((math.nan, math.nan),)
        p_hi = max(hi for _, hi in pid.stable_inertia_ratios) if pid.stable_inertia_ratios else 0.0
        ok = h_lo == 0.0 and h_hi == math.inf and p_hi < math.inf
        claims.append(Claim(
            id="hinf_robust_to_inertia", source="Section 4.2",
            statement="The H-infinity design is more robust to variations in the joint's inertia than the PID, "
                      "because it has an infinite gain margin.",
            measured={"hinf_stable_ratios": [list(iv) for iv in hinf.stable_inertia_ratios],
                      "pid_stable_ratios": [list(iv) for iv in pid.stable_inertia_ratios]},
            holds=ok, reason=f"exact stable sets of I/I_hat: H-infinity ({h_lo:g}, {h_hi:g}), PID (0, {p_hi:.4g}); "
                             f"the PID loses stability once I exceeds {p_hi:.3g} I_hat"))
    return tuple(claims)
