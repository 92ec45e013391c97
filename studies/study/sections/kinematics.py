"""Section: joint geometry, actuator lengths and Jacobian (paper Section 3, Eqs. 1-7)."""

from __future__ import annotations

import math

import numpy as np

from allocation.kinematics import JointGeometry

from studies.study.figures import new_figure, save_figure
from studies.study.claims import PAPER_CLAIMS
from studies.study.report_model import Paragraph, SectionResult

__all__ = ["run", "geometry_from_config", "TITLE"]

TITLE = "Kinematics (Section 3)"

# Round trip gamma -> (rho1, rho2) -> gamma with the sensor rule: arccos near its
# ends loses half the digits, so 1e-6 rad is a round-off bound, not a fit.
_ROUND_TRIP_TOL_RAD = 1e-6
# Central differences with h = 1e-6 rad: truncation ~h^2, round-off ~eps/h.
_JACOBIAN_RTOL = 1e-6


def geometry_from_config(config) -> JointGeometry:
    """The joint geometry of the study's ``[kinematics]`` table.

    Parameters
    ----------
    config : StudyConfig
        The study.

    Returns
    -------
    JointGeometry
    """
    g = config.geometry
    return JointGeometry(psi=math.radians(g.psi_deg), crank=g.crank_m, min_length=g.min_length_m)


def run(config, context) -> SectionResult:
    """Run this section: the kinematics claims (Eqs. 1-7) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    geometry = geometry_from_config(config)
    lo, hi = geometry.angle_range
    gamma = np.linspace(lo, hi, 2001)
    rho1, rho2 = geometry.lengths(gamma)
    recovered = geometry.angle_from_lengths(rho1, rho2)
    round_trip = float(np.max(np.abs(recovered - gamma)))
    jac = geometry.jacobian(gamma)
    h = 1e-6
    inner = (gamma > lo + h) & (gamma < hi - h)
    r1p, r2p = geometry.lengths(gamma[inner] + h)
    r1m, r2m = geometry.lengths(gamma[inner] - h)
    fd = np.stack([(r1p - r1m) / (2 * h), (r2p - r2m) / (2 * h)], axis=-1)
    jac_err = float(np.max(np.abs(fd - jac[inner])) / np.max(np.abs(jac)))
    holds = round_trip <= _ROUND_TRIP_TOL_RAD and jac_err <= _JACOBIAN_RTOL
    claim = PAPER_CLAIMS["kinematics"].judged(
        measured={"max_round_trip_error_rad": round_trip, "max_jacobian_rel_error_vs_finite_difference": jac_err,
                  "angle_range_rad": [lo, hi]},
        holds=holds,
        reason=(f"round trip within {round_trip:.2g} rad over [{lo:.3f}, {hi:.3f}] rad; Eq. 7 matches a central "
                f"difference of Eqs. 1-2 to {jac_err:.2g} relative"))

    fig, axes = new_figure(1, 3, width=13.0, height=4.0)
    ax = axes[0, 0]
    lam, r = geometry.lam, geometry.crank
    anchors = np.array([[lam, 0.0], [lam * math.cos(geometry.psi), lam * math.sin(geometry.psi)]])
    circle = np.linspace(0, 2 * math.pi, 200)
    ax.plot(r * np.cos(circle), r * np.sin(circle), ":", color="0.6", label="crank circle")
    for angle, style in ((lo + 0.15 * (hi - lo), "C0"), (0.5 * (lo + hi), "C1"), (lo + 0.85 * (hi - lo), "C2")):
        tip = np.array([r * math.cos(angle), r * math.sin(angle)])
        ax.plot([0, tip[0]], [0, tip[1]], "-", color=style, lw=3)
        for anchor in anchors:
            ax.plot([anchor[0], tip[0]], [anchor[1], tip[1]], "-", color=style, lw=1)
        ax.plot([], [], "-", color=style, label=f"gamma = {math.degrees(angle):.0f} deg")
    ax.plot(anchors[:, 0], anchors[:, 1], "ks", label="actuator bases")
    ax.plot(0, 0, "ko")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("Joint geometry (Figure 2)")
    ax.legend(fontsize=7, loc="best")
    ax = axes[0, 1]
    ax.plot(np.degrees(gamma), rho1, label="rho1 (Eq. 1)")
    ax.plot(np.degrees(gamma), rho2, label="rho2 (Eq. 2)")
    ax.set_xlabel("joint angle gamma (deg)")
    ax.set_ylabel("actuator length (m)")
    ax.set_title("Actuator lengths")
    ax.legend()
    ax = axes[0, 2]
    ax.plot(np.degrees(gamma), jac[:, 0], label="j1")
    ax.plot(np.degrees(gamma), jac[:, 1], label="j2")
    ax.set_xlabel("joint angle gamma (deg)")
    ax.set_ylabel("moment arm (m)")
    ax.set_title("Jacobian (Eq. 7)")
    ax.legend()
    figure = save_figure(fig, context.out_dir, "kinematics",
                         "Joint geometry, actuator lengths (Eqs. 1-2) and Jacobian (Eq. 7) over the valid range",
                         {"gamma_rad": gamma, "rho1_m": rho1, "rho2_m": rho2, "j1_m": jac[:, 0], "j2_m": jac[:, 1]})
    text = Paragraph(f"Geometry: {geometry.describe()}. Valid angle range [{math.degrees(lo):.1f}, {math.degrees(hi):.1f}] deg "
                     "(where the sensor-redundancy rule inverts Eqs. 1-2; derived in allocation/kinematics.py).")
    return SectionResult(name="kinematics", title=TITLE, blocks=(text, figure), claims=(claim,),
                         data={"angle_range_rad": [lo, hi], "round_trip_error_rad": round_trip,
                               "jacobian_rel_error": jac_err})
