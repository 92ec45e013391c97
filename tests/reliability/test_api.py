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
