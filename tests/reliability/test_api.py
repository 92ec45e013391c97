"""Bad and extreme input at the library's public boundary: InvalidArgumentError naming the argument.

The same kinds as the command-line tables (NaN, inf, zero, negative, denormal,
huge, wrong shape, sizes beyond the machine), called directly, so a caller of
the API gets the contract the command line relies on.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError


def _geometry(**kw):
    from allocation import DEFAULT_GEOMETRY, JointGeometry
    options = {"psi": DEFAULT_GEOMETRY.psi, "crank": DEFAULT_GEOMETRY.crank,
               "min_length": DEFAULT_GEOMETRY.min_length} | kw
    return JointGeometry(**options)


def _allocate(tau, **kw):
    from allocation import DEFAULT_GEOMETRY, allocate
    return allocate(DEFAULT_GEOMETRY.jacobian(0.3), tau, **kw)


def _blend(weight):
    from allocation import DEFAULT_GEOMETRY, blended_allocation
    return blended_allocation(DEFAULT_GEOMETRY.jacobian(0.3), 1.0, weight=weight)


def _simulate(**kw):
    from hinfdesign.paper.controllers import paper_controller
    from studies.simulation.joint import JointParameters, simulate
    from studies.simulation.trajectories import experiment_trajectory
    options = {"duration": 0.01, "rate_hz": 1000.0} | kw
    return simulate(paper_controller("pd"), JointParameters.batch(inertia=0.71), experiment_trajectory(), **options)


def _sweep(ratios, omega=None):
    from hinfdesign.paper.controllers import paper_controller
    from studies.sweeps.linear import linear_sweep
    return linear_sweep(paper_controller("pd"), ratios, omega=omega)


def _montecarlo(**kw):
    from studies.montecarlo.campaign import monte_carlo
    from studies.simulation.trajectories import experiment_trajectory
    options = {"samples": 2, "duration": 0.01, "trajectory": experiment_trajectory()} | kw
    return monte_carlo(("pd",), **options)


def _youla(**kw):
    from hinfdesign.synthesis.problem import paper_problem
    from hinfdesign.synthesis.youla.design import youla_synthesis
    return youla_synthesis(paper_problem(), **kw)


def _plant(inertia):
    from hinfdesign.paper.plant import joint_plant
    return joint_plant(inertia)


def _problem(plant, **weights):
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    return mixed_sensitivity_problem(plant, **(weights or {"w1": "1/(s+1)"}))


def _synthesize(problem):
    from hinfdesign.synthesis.registry import synthesize
    return synthesize(problem)


def _analyze_loop(controller):
    from hinfdesign.analysis import analyze_loop
    return analyze_loop(controller)


def _simulate_controller(controller):
    from studies.simulation.joint import JointParameters, simulate
    from studies.simulation.trajectories import experiment_trajectory
    return simulate(controller, JointParameters.batch(inertia=0.71), experiment_trajectory(), duration=0.01)


def _load_design(path):
    from studies.design_file import load_design
    return load_design(path)


def _parse(text):
    from hinfdesign.synthesis.tf_expression import parse_rational
    return parse_rational(text)


CASES = [
    (lambda: _geometry(psi=math.nan), "psi"),
    (lambda: _geometry(psi=math.pi), "psi"),
    (lambda: _geometry(crank=-1.0), "crank"),
    (lambda: _geometry(min_length=math.inf), "min_length"),
    (lambda: _allocate(math.nan), "tau"),
    (lambda: _allocate(1.0, fmin=5.0, fmax=1.0), "fmin"),
    (lambda: _blend(1.5), "weight"),
    (lambda: _blend(math.nan), "weight"),
    (lambda: _simulate(duration=math.inf), "duration"),
    (lambda: _simulate(duration=0.0), "duration"),
    (lambda: _simulate(rate_hz=1e12), "rate"),
    (lambda: _simulate(duration=1e7), "rate_hz"),             # 1e10 steps: memory (studies.resources)
    (lambda: _sweep([-1.0, 1.0]), "ratio"),
    (lambda: _sweep([1.0, math.nan]), "ratios"),
    (lambda: _sweep(np.ones(10), omega=np.array([])), "omega"),
    (lambda: _sweep(np.array([])), "ratios"),
    (lambda: _montecarlo(samples=0), "samples"),
    (lambda: _montecarlo(samples=10**8), "samples"),           # time (studies.resources)
    (lambda: _montecarlo(chunk_size=0), "chunk_size"),
    (lambda: _youla(basis_size=65), "basis_size"),             # MAX_BASIS_SIZE
    (lambda: _youla(basis_pole=1e-9), "basis_pole"),           # BASIS_POLE_RANGE
    (lambda: _youla(formulation="bogus"), "formulation"),
    (lambda: _parse("-" * 500 + "s"), "expression"),
    (lambda: _parse("1.2.3"), "expression"),
    (lambda: _parse(12), "expression"),
    (lambda: _plant(1e-320), "inertia"),                      # denormal: the design's arithmetic underflows
    (lambda: _plant(1e300), "inertia"),
    # wrong types: refused by the argument's name, not by an AttributeError or TypeError deep inside
    (lambda: _synthesize("x"), "problem"),
    (lambda: _synthesize(None), "problem"),
    (lambda: _analyze_loop(None), "controller"),
    (lambda: _analyze_loop("hinf"), "controller"),
    (lambda: _simulate_controller("pid"), "controller"),
    (lambda: _simulate_controller(None), "controller"),
    (lambda: _montecarlo(samples=True), "samples"),
    (lambda: _montecarlo(samples=2.0), "samples"),
    (lambda: _montecarlo(samples="2"), "samples"),
    (lambda: _montecarlo(chunk_size=True), "chunk_size"),
    (lambda: _load_design(None), "--controller-file"),
    (lambda: _load_design(3), "--controller-file"),
    (lambda: _load_design(b"design.json"), "--controller-file"),
    (lambda: _load_design("a\x00b.json"), "--controller-file"),
    (lambda: _geometry(psi=np.array(True)), "psi"),
    (lambda: _geometry(psi=np.array([1.0])), "psi"),
    (lambda: _geometry(crank=np.array(-1.0)), "crank"),
    # sizes: plants and weights above hinfdesign.validation.MAX_SYSTEM_ORDER
    (lambda: _problem("1/s^64"), "plant"),
    (lambda: _problem("1/s^21"), "plant"),
    (lambda: _problem("1/s^2", w1="1/(s+1)^21"), "w1"),
    (lambda: _problem("1/s^2", w3="(s+1)^21/(s+2)^21"), "w3"),
    (lambda: _problem("0"), "plant"),
]


@pytest.mark.parametrize("call, name", CASES, ids=[f"{i}-{c[1]}" for i, c in enumerate(CASES)])
def test_bad_api_input_names_the_argument(call, name):
    with pytest.raises(InvalidArgumentError) as info:
        call()
    assert name in str(info.value)


def test_require_resources_names_both_numbers():
    from studies.resources import MAX_SECONDS, require_resources

    with pytest.raises(InvalidArgumentError, match=r"points=7 .* about 2 h"):
        require_resources("points", 7, seconds=2 * MAX_SECONDS if MAX_SECONDS == 3600 else 7200)
    with pytest.raises(InvalidArgumentError, match=r"needs about 1e\+06 GB"):
        require_resources("points", 7, memory_bytes=1e15)
    require_resources("points", 7, memory_bytes=1e3, seconds=1.0)  # small: no error


def test_zero_dimensional_arrays_are_their_numbers():
    """np.array(1.0) is the number 1.0 wherever a number is asked for (the psi case of issue's low list)."""
    from hinfdesign.validation import require_finite, require_positive

    assert _geometry(psi=np.array(1.0), crank=np.array(0.05)) == _geometry(psi=1.0, crank=0.05)
    assert require_positive("x", np.array(2)) == 2.0 and require_finite("x", np.array(-3.5)) == -3.5
    with pytest.raises(InvalidArgumentError, match="x="):
        require_finite("x", np.array(np.nan))


def test_the_highest_order_accepted_is_max_system_order():
    """An order-20 plant builds (the limit is inclusive); 21 is refused with the number."""
    from hinfdesign.validation import MAX_SYSTEM_ORDER

    assert MAX_SYSTEM_ORDER == 20
    assert _problem("1/(s+1)^20").plant.den[0][0].size == 21
    with pytest.raises(InvalidArgumentError, match="order 21.*at most 20"):
        _problem("1/(s+1)^21")
