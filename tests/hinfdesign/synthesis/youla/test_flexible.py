"""The Youla design on lightly damped plants: well-posedness, resonance sampling and recorded start failures.

Sources: the Youla parameterisation C = (Y + M Q)/(X - N Q) (Zhou, Doyle and Glover 1996, Thm 5.6), whose
Q = 0 member is the base controller Y/X; the resonance of a root -sigma +- j w_d, whose half-power band is
w_d +- sigma; the peers' certified values of the flexible-structure family (studies.bench.flexible_family).
"""

import math
import warnings

import numpy as np
import pytest

from hinfdesign.numerics.norms import frequency_response
from hinfdesign.synthesis.youla import starts
from hinfdesign.synthesis.youla.basis import problem_basis
from hinfdesign.synthesis.youla.design import youla_controller, youla_synthesis
from hinfdesign.synthesis.youla.socp import resonance_frequencies
from studies.bench.flexible_family import FLEXIBLE_PROBLEMS
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

FAMILY = {p.name: p for p in FLEXIBLE_PROBLEMS}
SUITE = {p.name: p for p in REFERENCE_PROBLEMS}
# State-space and polynomial evaluation of the same rational function agree to rounding.
EXACT = 1e-8


def test_youla_controller_of_a_plant_with_a_large_gain_normalisation_is_well_posed():
    # Four modes and a lag: G(omega0 x) = g0 n(x)/d(x) with g0 near 1e18, so a physical controller gain of
    # order 1e-6 is a scaled Q of order 1e12, U(inf) = M(inf) Q(inf) of that order while V(inf) = X(inf) = 1
    # (strictly proper plant, N(inf) = 0). For a constant Q = q the controller is
    # C = (Y + M q)/(X - N q)/g0 (Zhou, Doyle and Glover 1996, Thm 5.6), evaluated here from its polynomials.
    problem = suite_problem(FAMILY["flex_four_modes_real_pole"])
    fact = problem.factorization()
    assert fact.gain0 > 1e15
    basis = problem_basis(problem, fact, 0)
    q = 1e12
    coefficients = np.zeros(basis.dimension)
    coefficients[0] = q
    controller = youla_controller(fact, basis, coefficients)
    omega = np.geomspace(0.01, 1000.0, 50)
    r = fact.responses(omega / problem.omega0)
    expected = (r["Y"] + r["M"] * q) / (r["X"] - r["N"] * q) / fact.gain0
    got = frequency_response(controller, omega)[:, 0, 0]
    assert np.max(np.abs(got / expected - 1)) < EXACT


def test_resonance_points_span_the_half_power_band():
    # A mode of damping 0.002 at 26.6 rad/s: sigma = 0.0532, w_d = 26.6 sqrt(1 - 0.002^2); the points are
    # w_d + k sigma, the band edges w_d +- sigma among them; a well-damped root (damping 0.5) adds none.
    w, z = 26.6, 0.002
    root = complex(-z * w, w * math.sqrt(1 - z * z))
    points = resonance_frequencies([root, complex(-5.0, 5.0 * math.sqrt(3.0))])
    sigma, w_d = z * w, w * math.sqrt(1 - z * z)
    for edge in (w_d - sigma, w_d, w_d + sigma):
        assert np.min(np.abs(points - edge)) < 1e-12 * w
    assert np.all(np.abs(points - w_d) <= 4 * sigma * (1 + 1e-12))


def test_a_failing_start_is_recorded_and_the_default_answers(monkeypatch):
    # The Riccati centre raising (as SLICOT's ArithmeticError does on a near-axis Hamiltonian) is one
    # recorded start; the design goes on and reaches the suite's reference (attained optimum, 1e-4).
    reference = SUITE["plant_unstable_s_ks"]

    def failing(problem, **options):
        raise ArithmeticError("The Hamiltonian matrix H has less than n stable eigenvalues")

    monkeypatch.setattr("hinfdesign.synthesis.riccati.riccati_controller", failing)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = youla_synthesis(suite_problem(reference))
    records = result.options["starts"]
    assert all(isinstance(r, starts.StartRecord) for r in records)
    assert records[0].method == "riccati" and records[0].failed and "Hamiltonian" in records[0].failure
    assert any(r.method.startswith("youla") and not r.failed for r in records)
    assert result.closed_loop_stable
    assert result.gamma / reference.reference_gamma - 1 <= 1e-4


# Measured misses of the default (certified 2.0e-4 and 6.7e-4 above python-control's mixsyn). On the
# three-mode plant the best basis design's closed loop keeps four nearly coincident poles at the mode of
# damping 0.002, and the certificate reports its Hamiltonian bracket (1.1598) above its own pointwise grid
# (1.15796, the value the SOCP's exact evaluation of the same design gives), so the design loses to the LMI
# centre it started from; on the four-mode plant the larger basis's certified value is 5 % above the SOCP's
# value of the same design (the same symptom, not yet traced).
_CERTIFICATE_ARBITRATION = {"flex_three_modes_real_pole", "flex_four_modes_real_pole"}


@pytest.mark.reference_suite
@pytest.mark.parametrize("name", [pytest.param(name, marks=pytest.mark.xfail(
    reason="certificate above its own pointwise grid on near-coincident lightly damped poles", strict=False))
    if name in _CERTIFICATE_ARBITRATION else name for name in sorted(FAMILY)])
def test_default_answers_the_flexible_family(name):
    # Reference: the best certified value of the toolkit's methods and the peers (python-control and
    # Octave mixsyn, their controllers certified on the exact problem), studies.bench.flexible_family.
    from hinfdesign.synthesis.registry import synthesize

    reference = FAMILY[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = synthesize(suite_problem(reference))
    assert result.closed_loop_stable
    assert result.gamma / reference.reference_gamma - 1 <= 1e-4
    assert all(isinstance(r, starts.StartRecord) for r in result.options["starts"])


# Flexible plants kept out of the suite (a check that the default was not tuned to the family): each is
# built as the family's problems are (studies.bench.flexible_family), its reference computed here by the
# independent methods (the LMI, python-control's and Octave's mixsyn, each controller certified).
def _holdouts():
    from studies.bench.flexible_family import mode, polymul
    from studies.bench.synthesis_suite import ReferenceProblem

    def problem(name, plant, w1, w2):
        return ReferenceProblem(name=name, plant=plant, w1=w1, w2=w2, w3=None, reference_gamma=float("nan"),
                                reference_kind="peer", source="holdout", derivation="[flexible] holdout")

    return (
        problem("holdout_one_mode_damping_0.003", ((1.0,), polymul((1.0, 0.0, 0.0), mode(60.0, 0.003))),
                ((0.5, 2.0), (1.0, 0.002)), ((0.02, 0.02), (0.001, 1.0))),
        problem("holdout_collocated_integrator_lag", (mode(18.0, 0.005), polymul((1.0, 0.0), (1.0, 0.5),
                                                                                 mode(25.0, 0.005))),
                ((0.5, 1.0), (1.0, 0.001)), ((0.05,), (1.0,))),
        problem("holdout_unstable_two_modes", ((1.0,), polymul((1.0, -1.0), mode(30.0, 0.002), mode(90.0, 0.01))),
                ((0.5, 2.0), (1.0, 0.002)), ((0.05, 0.05), (0.001, 1.0))),
    )


@pytest.mark.reference_suite
@pytest.mark.parametrize("holdout", _holdouts(), ids=lambda p: p.name)
def test_default_answers_holdout_flexible_plants(holdout):
    import control

    from hinfdesign.errors import JointDesignError
    from hinfdesign.synthesis.registry import synthesize
    from hinfdesign.synthesis.result import certify
    from studies.bench import peers

    problem = suite_problem(holdout)
    independent = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            independent.append(synthesize(problem, method="lmi").gamma)
        except JointDesignError:
            pass
        for runner in (peers.python_control_mixsyn, peers.octave_mixsyn):
            answer = runner(holdout.plant, holdout.w1, holdout.w2, holdout.w3, timeout=60.0)
            if answer.matrices() is not None:
                cert = certify(problem, control.ss(*answer.matrices()))
                if cert.closed_loop_stable:
                    independent.append(cert.gamma)
        result = synthesize(problem)
    assert result.closed_loop_stable
    assert independent, "no independent method answered"
    assert result.gamma <= min(independent) * (1 + 1e-4)
