"""Tests of the generalized plant and its loop shift (hinfdesign.synthesis.generalized_plant)."""

import control
import numpy as np
import pytest

from hinfdesign.synthesis.generalized_plant import StateSpaceMatrices, generalized_plant, undo_loop_shift
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, stacked_response

# Frequency responses of the same closed loop computed two ways agree to round-off.
ROUND_OFF_RTOL = 1e-9


def lft_response(plant, k: StateSpaceMatrices, omega):
    """T_zw(j w) of the generalized plant closed by u = K y, evaluated pointwise (no state space), shape (w, z, w)."""
    out = []
    for w in omega:
        s = 1j * w

        def tf(a, b, c, d):
            return c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d if a.size else d
        p11 = tf(plant.a, plant.b1, plant.c1, plant.d11)
        p12 = tf(plant.a, plant.b2, plant.c1, plant.d12)
        p21 = tf(plant.a, plant.b1, plant.c2, plant.d21)
        p22 = tf(plant.a, plant.b2, plant.c2, plant.d22)
        kk = tf(k.a, k.b, k.c, k.d)
        out.append(p11 + p12 @ kk @ np.linalg.solve(np.eye(p22.shape[0]) - p22 @ kk, p21))
    return np.array(out)


def test_biproper_plant_gives_d22_and_the_loop_shift_preserves_the_closed_loop():
    # G = (s - 2)/(s + 3) has D_g = 1, so D22 = -1/gain0 in the scaled units (module docstring). The loop of P with K = K0 (1 + D22 K0)^-1
    # is the loop of the shifted plant with K0 (ZDG Sec. 17.2); both are evaluated pointwise here.
    problem = mixed_sensitivity_problem("(s-2)/(s+3)", w1="(s/2+1)/(s+1e-3)", w3="0.1", omega0=1.0)
    plant = generalized_plant(problem, epsilon=0.1)
    assert plant.biproper and plant.d22[0, 0] * plant.gain0 == pytest.approx(-1.0)
    k0 = StateSpaceMatrices(a=np.array([[-4.0]]), b=np.array([[2.0]]), c=np.array([[1.5]]), d=np.array([[0.3]]))
    omega = np.geomspace(1e-2, 1e2, 7)
    shifted = lft_response(plant.loop_shifted(), k0, omega)
    recovered = lft_response(plant, undo_loop_shift(k0, plant.d22), omega)
    np.testing.assert_allclose(recovered, shifted, rtol=ROUND_OFF_RTOL)


def test_generalized_plant_closed_by_c_is_the_weighted_stack_of_the_problem():
    # Independent check of the D_g terms: the LFT of P with C equals [W1 S; -W3 T] from G, C, W pointwise
    # (hinfdesign.synthesis.problem.stacked_response); the weights here have no imaginary-axis poles, so
    # epsilon shifts nothing.
    problem = mixed_sensitivity_problem("(s-2)/(s+3)", w1="(s/2+1)/(s+1)", w3="(s+1)/(0.1*s+2)", omega0=1.0)
    plant = generalized_plant(problem, epsilon=0.1)
    controller = control.ss([[-4.0]], [[2.0]], [[1.5]], [[0.3]])
    k = StateSpaceMatrices(a=controller.A, b=controller.B, c=controller.C * plant.gain0,
                           d=controller.D * plant.gain0)  # C = C_scaled / gain0
    omega = np.geomspace(1e-2, 1e2, 7)
    # z3 = W3 G u with u = -C (d + G u) is -W3 T d: the same magnitude, the opposite sign of the stack's W3 T
    expected = stacked_response(problem, controller, omega)[:, [0, 2]] * np.array([1.0, -1.0])
    np.testing.assert_allclose(lft_response(plant, k, omega)[:, :, 0], expected, rtol=ROUND_OFF_RTOL)
