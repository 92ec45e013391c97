"""Tests of balanced truncation (hinfdesign.numerics.reduction)."""

import control
import numpy as np
import pytest

from hinfdesign.numerics.norms import frequency_response, hinf_norm
from hinfdesign.numerics.reduction import balanced_realization, reduce_controller, stable_unstable_split


def test_error_bound_holds_and_nonminimal_modes_are_removed():
    # A 4th-order system whose (s+3) factor cancels exactly: order 3 is exact (Glover bound 0).
    system = control.ss(control.tf(np.polymul([1.0, 3.0], [1.0, 1.0]),
                                   np.polymul([1.0, 3.0], np.polymul([1.0, 2.0], [1.0, 5.0, 10.0]))))
    reduced = reduce_controller(system, rtol=1e-10)
    assert reduced.order == 3 and reduced.error_bound < 1e-8
    for order in (1, 2):
        cut = reduce_controller(system, order=order)
        error = hinf_norm(control.ss(system) - cut.system).value
        assert error <= cut.error_bound * (1 + 1e-9)  # Zhou-Doyle-Glover Thm 7.9


def test_unstable_part_is_kept():
    system = control.ss(control.tf([1.0, 2.0], np.polymul([1.0, -1.0], [1.0, 4.0])))
    (_, _, _, _), (au, _, _) = stable_unstable_split(*(np.asarray(m) for m in (system.A, system.B, system.C,
                                                                             system.D)))
    assert au.shape == (1, 1) and au[0, 0] == pytest.approx(1.0)
    reduced = reduce_controller(system)
    omega = np.array([0.1, 1.0, 10.0])
    np.testing.assert_allclose(frequency_response(reduced.system, omega), frequency_response(system, omega),
                               rtol=1e-10)


def test_balanced_realization_has_equal_diagonal_gramians():
    balanced = balanced_realization(control.tf([1.0, 1.0], [1.0, 3.0, 2.0, 1.0]))
    import scipy.linalg
    a, b, c = (np.asarray(m) for m in (balanced.A, balanced.B, balanced.C))
    p = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    q = scipy.linalg.solve_continuous_lyapunov(a.T, -c.T @ c)
    np.testing.assert_allclose(p, q, atol=1e-10)
    np.testing.assert_allclose(p, np.diag(np.diag(p)), atol=1e-10)


def test_residualization_keeps_the_dc_gain_and_obeys_the_bound():
    # Singular perturbation of a balanced realisation: G_r(0) = G(0) exactly and
    # ||G - G_r||_inf <= 2 (sigma_{r+1} + ... + sigma_n) (Liu and Anderson 1989, Thm 3.2).
    system = control.ss(control.tf([1.0, 4.0, 3.0], np.polymul([1.0, 2.0], [1.0, 5.0, 10.0])))
    dc = 3.0 / 20.0  # G(0) of the transfer function above
    for order in (1, 2):
        cut = reduce_controller(system, order=order, method="residualize")
        assert cut.order == order
        assert frequency_response(cut.system, np.array([0.0]))[0, 0, 0].real == pytest.approx(dc, rel=1e-10)
        assert hinf_norm(system - cut.system).value <= cut.error_bound * (1 + 1e-9)


def test_a_static_input_weight_gives_plain_balanced_truncation():
    # Enns' weighted Gramian with V = v (a constant) is v^2 P, which scales the Hankel singular values by |v|
    # and leaves the balanced truncation itself unchanged (Enns 1984, Sec. 3).
    system = control.ss(control.tf([1.0, 1.0], [1.0, 3.0, 2.0, 1.0]))
    weight = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[3.0]])
    plain = reduce_controller(system, order=2)
    weighted = reduce_controller(system, order=2, input_weight=weight)
    omega = np.geomspace(1e-2, 1e2, 9)
    np.testing.assert_allclose(frequency_response(weighted.system, omega), frequency_response(plain.system, omega),
                               rtol=1e-9)
    np.testing.assert_allclose(weighted.hankel_singular_values, 3.0 * plain.hankel_singular_values, rtol=1e-9)
    assert np.isnan(weighted.error_bound)  # no a-priori bound is claimed for a weighted truncation


def test_reduction_method_is_checked():
    from hinfdesign.errors import InvalidArgumentError
    with pytest.raises(InvalidArgumentError, match="method"):
        reduce_controller(control.tf([1.0], [1.0, 1.0]), method="chop")
