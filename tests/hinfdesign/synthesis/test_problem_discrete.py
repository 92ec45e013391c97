"""Discrete-time systems are refused, never read as continuous (every design here is in s, Eqs. 11-22)."""

import control
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.synthesis.problem import mixed_sensitivity_problem


@pytest.mark.parametrize("dt", [0.01, True])
def test_a_discrete_time_plant_is_refused_by_name(dt):
    with pytest.raises(InvalidArgumentError, match="^plant=.*discrete-time"):
        mixed_sensitivity_problem(control.tf([1.0], [1.0, 0.5], dt), w1=control.tf([1.0], [1.0, 1.0]))


def test_a_discrete_time_weight_is_refused_by_name():
    with pytest.raises(InvalidArgumentError, match="^w1=.*discrete-time"):
        mixed_sensitivity_problem(control.tf([1.0], [1.0, 1.0]), w1=control.tf([1.0], [1.0, 0.5], 0.1))


@pytest.mark.parametrize("function", [tf_coefficients, hinf_norm])
def test_numerics_refuse_discrete_time(function):
    with pytest.raises(InvalidArgumentError, match="discrete-time"):
        function(control.ss(control.tf([1.0], [1.0, 0.5], 0.1)))


def test_continuous_time_is_accepted():
    problem = mixed_sensitivity_problem(control.tf([1.0], [1.0, 1.0]), w1=control.tf([0.5], [1.0]))
    assert problem.plant.dt == 0
