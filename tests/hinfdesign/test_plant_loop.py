r"""Loop analysis of any plant: the loop 1/(s (s + 2)) with a constant gain k = 8, by hand.

L = 8/(s (s + 2)), chi = s^2 + 2 s + 8: poles -1 +- j sqrt(7); a second-order
loop with positive coefficients for every gain factor g > 0, so the gain
margins are inf (up) and 0 (down). Crossover |L(jw)| = 1: w^2 (w^2 + 4) = 64,
w^2 = -2 + sqrt(68); phase margin 180 - 90 - atan(w/2) = 90 - atan(w/2) deg.
T = 8/(s^2 + 2 s + 8) has w_n = sqrt(8), zeta = 1/sqrt(8), so
peak |T| = 1/(2 zeta sqrt(1 - zeta^2)) (Skogestad and Postlethwaite, Eq. 2.55);
S(inf) = 1.
"""

import math

import control
import pytest

from hinfdesign.analysis import analyze_loop
from hinfdesign.paper.controllers import paper_controller
from hinfdesign.paper.plant import joint_plant
from hinfdesign.plant_loop import analyze_plant_loop

RTOL = 1e-9  # closed forms and exact polynomial roots; the certified peaks are converged to ~1e-12


def test_constant_gain_on_a_type_one_plant_by_hand():
    out = analyze_plant_loop(control.tf([1.0], [1.0, 2.0, 0.0]), control.tf([8.0], [1.0]))
    crossover = math.sqrt(-2.0 + math.sqrt(68.0))
    zeta = 1.0 / math.sqrt(8.0)
    assert out.stable
    assert out.gain_margin == math.inf and out.gain_margin_lower == 0.0
    assert out.crossover_rad_s == pytest.approx(crossover, rel=RTOL)
    assert out.phase_margin_deg == pytest.approx(90.0 - math.degrees(math.atan(crossover / 2.0)), rel=RTOL)
    assert out.peak_complementary == pytest.approx(1.0 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-6)
    assert sorted(p.imag for p in out.closed_loop_poles) == pytest.approx([-math.sqrt(7.0), math.sqrt(7.0)])
    assert all(p.real == pytest.approx(-1.0) for p in out.closed_loop_poles)


def test_an_unstable_loop_reports_inf_peaks():
    """1/(s - 1) with gain 0.5: chi = s - 0.5, unstable; stable only for gain factors above 2."""
    out = analyze_plant_loop(control.tf([1.0], [1.0, -1.0]), control.tf([0.5], [1.0]))
    assert not out.stable and out.peak_sensitivity == math.inf
    assert out.stable_gain_intervals[0][0] == pytest.approx(2.0)


def test_on_the_joint_plant_it_agrees_with_the_joint_analysis():
    """The joint-specific analysis (hinfdesign.analysis) forms chi = I s^2 d_C + n_C itself."""
    for name in ("hinf", "pid"):
        controller = paper_controller(name)
        general = analyze_plant_loop(joint_plant(0.36), controller.feedback)
        joint = analyze_loop(controller, inertia=0.36)
        assert general.phase_margin_deg == pytest.approx(joint.phase_margin_deg, rel=1e-12)
        assert general.gain_margin_lower == pytest.approx(joint.gain_margin_lower, rel=1e-12)
        assert general.peak_sensitivity == pytest.approx(joint.peak_sensitivity, rel=1e-9)
