"""Measured weight states (hinfdesign.synthesis.lmi.weight_states): the augmented plant and the filter that closes it.

Source: the module docstring's derivation. W1 is driven by o = -y, so a controller K_a(y, x_w) of the plant with
W1's states measured equals, in closed loop, the controller K = K_a(y, x_f) with the filter
x_f' = A_ww x_f + L_y y + L_u u of the original plant (x_f - x_w obeys e' = A_ww e, e(0) = 0). Both loops are
evaluated pointwise as linear fractional transformations, without a state-space interconnection.
"""

import numpy as np
import pytest

from hinfdesign.synthesis.generalized_plant import StateSpaceMatrices, generalized_plant
from hinfdesign.synthesis.lmi.weight_states import measure_weight_states
from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from tests.hinfdesign.synthesis.test_generalized_plant import lft_response

# The same closed loop computed two ways agrees to round-off.
ROUND_OFF_RTOL = 1e-9
OMEGA = np.logspace(-3, 3, 13)


def _controller(n_states: int, n_inputs: int, seed: int) -> StateSpaceMatrices:
    """A stable controller with generic (random) input and output matrices."""
    rng = np.random.default_rng(seed)
    a = -np.diag(np.linspace(0.5, 3.0, n_states)) + 0.1 * rng.standard_normal((n_states, n_states))
    return StateSpaceMatrices(a=a, b=rng.standard_normal((n_states, n_inputs)),
                              c=rng.standard_normal((1, n_states)), d=rng.standard_normal((1, n_inputs)))


@pytest.mark.parametrize("plant_expr", ["200/((10*s+1)*(0.05*s+1)^2)", "(s-2)/(s+3)"])
def test_filter_gives_the_same_closed_loop_as_the_measured_states(plant_expr):
    # A strictly proper plant and a biproper one (D22 != 0, so W1 also sees D_g u: L_u = 0 still, as o = -y).
    problem = mixed_sensitivity_problem(plant_expr, w1="(s/1.5+10)^2/(s+1e-3)^2", w2="0.1*(s+1)/(s+10)",
                                        w3="0.1", omega0=1.0)
    plant = generalized_plant(problem, epsilon=0.1)
    augmented, weight_filter = measure_weight_states(plant)
    n_w1 = 2
    assert augmented.c2.shape == (1 + n_w1, plant.a.shape[0])
    assert np.array_equal(augmented.d22[1:], np.zeros((n_w1, 1)))
    k_augmented = _controller(3, 1 + n_w1, seed=1)
    k = weight_filter.close(k_augmented)
    assert k.a.shape[0] == 3 + n_w1 and k.b.shape[1] == 1
    np.testing.assert_allclose(lft_response(plant, k, OMEGA), lft_response(augmented, k_augmented, OMEGA),
                               rtol=ROUND_OFF_RTOL, atol=0)


def test_effort_weight_states_are_reconstructed_from_u():
    # W2 is driven by u only (x' = A x + B u): L_y = 0, L_u = B, and the filter feeds the controller's own output.
    problem = mixed_sensitivity_problem("1/((s+1)*(s+2))", w1="(s/2+1)/(s+1e-2)", w2="0.1*(s+1)/(s+10)",
                                        omega0=1.0)
    plant = generalized_plant(problem, epsilon=0.1)
    augmented, weight_filter = measure_weight_states(plant, ("w1_s", "w2_cs"))
    assert augmented.c2.shape[0] == 3
    assert np.any(weight_filter.l_u) and np.any(weight_filter.l_y)
    k_augmented = _controller(2, 3, seed=2)
    np.testing.assert_allclose(lft_response(plant, weight_filter.close(k_augmented), OMEGA),
                               lft_response(augmented, k_augmented, OMEGA), rtol=ROUND_OFF_RTOL, atol=0)


def test_complementary_weight_states_are_not_reconstructible():
    # W3 is driven by G u, i.e. by the plant's states, which the controller does not measure.
    problem = mixed_sensitivity_problem("1/((s+1)*(s+2))", w1="(s/2+1)/(s+1e-2)", w3="(s+1)/(0.1*s+10)",
                                        omega0=1.0)
    plant = generalized_plant(problem, epsilon=0.1)
    unchanged, weight_filter = measure_weight_states(plant, ("w3_t",))
    assert weight_filter is None and unchanged is plant
    assert [name for name, _, _ in plant.blocks] == ["w1_s", "w3_t"]
