"""Tests of the robust-servomechanism PID, paper Eqs. (12)-(17); derivation in hinfdesign/paper/servo.py."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.servo import DEFAULT_PID_POLES, pd_design, servo_pid_design


@settings(max_examples=40, deadline=None)
@given(scale=st.floats(1.0, 100.0), zeta=st.floats(0.3, 0.99), real=st.floats(0.2, 5.0))
def test_pid_gains_reproduce_the_chosen_poles(scale, zeta, real):
    pair = scale * np.array([-zeta + 1j * math.sqrt(1 - zeta**2), -zeta - 1j * math.sqrt(1 - zeta**2)])
    poles = [*pair, -real * scale]
    design = servo_pid_design(poles=poles)
    # Closed loop with I = I_hat: s^3 + Kt_d s^2 + Kt_p s + Kt_i (Eqs. 14-17).
    # (compared as coefficients: roots of nearly repeated poles are ill-conditioned)
    np.testing.assert_allclose([1.0, design.kd, design.kp, design.ki], np.real(np.poly(poles)), rtol=1e-9)
    # Combination rules of the augmented state feedback (servo.py): Kt_p = K_p(1+K_2), ...
    k1, k2, k3 = design.augmented_gains
    assert design.kp == pytest.approx(design.pd.kp * (1 + k2))
    assert design.kd == pytest.approx(design.pd.kd + design.pd.kp * k3)
    assert design.ki == pytest.approx(design.pd.kp * k1)


def test_default_pid_reproduces_the_paper_margins_by_routh():
    # Routh on s^3 + g(Kt_d s^2 + Kt_p s + Kt_i): stable iff g > Kt_i/(Kt_d Kt_p) = 1/(1 + 2 zeta)^2.
    design = servo_pid_design()
    assert design.lower_gain_ratio == pytest.approx(1 / 2.8**2, rel=1e-12)
    assert 20 * math.log10(design.lower_gain_ratio) == pytest.approx(-18.0, abs=0.5)  # "about -18 dB"


def test_pd_places_its_pair_and_controller_scales_with_inertia():
    pd = pd_design(inertia_est=2.0)
    assert np.sort_complex(np.roots([1.0, pd.kd, pd.kp])) == pytest.approx(np.sort_complex(np.array(pd.poles)))
    num = np.squeeze(pd.controller.num[0][0])
    np.testing.assert_allclose(num, 2.0 * np.array([pd.kd, pd.kp]))


@pytest.mark.parametrize("poles", [[-1, -2], [1, -2, -3], [-1 + 1j, -2, -3], [float("nan"), -1, -2]])
def test_bad_poles_are_rejected(poles):
    with pytest.raises(InvalidArgumentError, match="^poles="):
        servo_pid_design(poles=poles)


def test_default_poles_are_stable():
    assert all(p.real < 0 for p in DEFAULT_PID_POLES)
