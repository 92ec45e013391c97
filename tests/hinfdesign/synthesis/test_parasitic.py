"""Tests of the residualisation of parasitic controller modes (hinfdesign.synthesis.parasitic)."""

import control
import numpy as np
import pytest

from hinfdesign.synthesis.parasitic import residualize_fast_modes

# The companion realisation of K has coefficients up to 1e16 (poles at +-1e8): the split of the slow mode loses
# about eps * 1e8 relative, so 1e-7 is round-off, not slack.
SPLIT_RTOL = 1e-7


def _system():
    # K = 2/(s + 1) + 3/(s + 1e8) - 5/(s - 1e8): the fast parts have DC values 3e-8 and +5e-8 (module docstring:
    # K_r = K_slow + their DC values), so K_r = 2/(s + 1) + 8e-8 exactly, whatever the realisation.
    k = control.tf([2.0], [1.0, 1.0]) + control.tf([3.0], [1.0, 1e8]) + control.tf([-5.0], [1.0, -1e8])
    system = control.ss(k)
    t = np.array([[1.0, 2.0, 0.0], [0.5, 1.0, 3.0], [0.0, 1.0, 1.0]])  # a non-orthogonal similarity
    t_inv = np.linalg.inv(t)
    return t_inv @ system.A @ t, t_inv @ system.B, system.C @ t, system.D


def test_fast_stable_and_unstable_modes_are_replaced_by_their_dc_values():
    a, b, c, d = residualize_fast_modes(*_system(), cutoff=1e6)
    assert a.shape == (1, 1)
    assert a[0, 0] == pytest.approx(-1.0, rel=SPLIT_RTOL)
    assert float((c @ b)[0, 0]) == pytest.approx(2.0, rel=SPLIT_RTOL)
    assert float(d[0, 0]) == pytest.approx(3e-8 + 5e-8, abs=SPLIT_RTOL * 1e-8)


def test_nothing_beyond_the_cutoff_leaves_the_realisation_alone():
    a, b, c, d = _system()
    out = residualize_fast_modes(a, b, c, d, cutoff=1e9)
    for x, y in zip(out, (a, b, c, d)):
        np.testing.assert_array_equal(x, y)
