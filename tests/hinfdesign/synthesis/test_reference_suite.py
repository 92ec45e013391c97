"""Default synthesis on the reference suite (studies.bench.synthesis_suite) and on the paper's problem.

Each reference value comes with its source and derivation in the suite: interpolation optima
(maximum modulus, Nevanlinna-Pick; "attained" or "infimum"), 2-Riccati bisection values of an
independent implementation ("peer"), and the paper's |W(inf)| = b/omega_a^3 (hinfdesign.paper.analytic,
item 4). A representative subset runs in the normal suite; ``-m reference_suite`` runs every problem.
"""

import math
import warnings

import pytest

from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.synthesis.registry import synthesize
from hinfdesign.synthesis.youla.design import youla_synthesis
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

# Issue acceptance: 1e-4 above an attained optimum or a peer's value, 1e-2 above an infimum.
ABOVE = {"attained": 1e-4, "peer": 1e-4, "infimum": 1e-2}
# Below the reference: a true optimum cannot be beaten beyond the certificate's accuracy (~1e-9, 1e-8 kept);
# a peer value is a Riccati bisection bracket trusted to about 1e-5 (suite docstring).
BELOW = {"attained": 1e-8, "infimum": 1e-8, "peer": 1e-5}
# Issue 4 acceptance on the paper's problem, Eq. 21.
PAPER_RTOL = 1e-6

# One of each kind, the fast ones (S&P Example 2.11 takes ~10 s, so it runs with the whole suite only):
# RHP zero, RHP zero and pole, T only, an unstable plant's S/KS problem against a peer value, the paper's family.
SUBSET = ("interp_rhp_zero_biproper_s", "interp_rhp_zero_pole_biproper_s", "interp_rhp_pole_t_only",
          "plant_unstable_s_ks", "paper_b_5omega_a_at_omega_a_15")
# auto is Youla with its default warm start (plus the closed form on the paper problem), so no worse up to the
# cutting planes' stopping tolerance (grid optimum and certificate agree to ~1e-8; 1e-6 kept).
AUTO_RTOL = 1e-6
BY_NAME = {p.name: p for p in REFERENCE_PROBLEMS}


def _check(reference, result):
    assert result.closed_loop_stable
    excess = result.gamma / reference.reference_gamma - 1
    assert -BELOW[reference.reference_kind] <= excess <= ABOVE[reference.reference_kind], (reference.name, excess)


def _designs(reference):
    problem = suite_problem(reference)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return synthesize(problem), youla_synthesis(problem)


def test_suite_is_large_and_documented():
    # Issue acceptance: at least 20 SISO problems, each with a source, a derivation and a kind.
    assert len(REFERENCE_PROBLEMS) >= 20
    for reference in REFERENCE_PROBLEMS:
        assert reference.source and reference.derivation.startswith("[")
        assert reference.reference_kind in ABOVE and reference.reference_gamma > 0


@pytest.mark.parametrize("name", SUBSET)
def test_default_synthesis_reaches_the_reference(name):
    reference = BY_NAME[name]
    auto, youla = _designs(reference)
    _check(reference, auto)
    _check(reference, youla)
    assert auto.gamma <= youla.gamma * (1 + AUTO_RTOL)
    assert any(str(entry).startswith("youla") for entry in auto.methods_tried)


@pytest.mark.reference_suite
@pytest.mark.parametrize("name", [p.name for p in REFERENCE_PROBLEMS if p.name not in SUBSET])
def test_default_synthesis_reaches_the_reference_on_the_whole_suite(name):
    reference = BY_NAME[name]
    auto, youla = _designs(reference)
    _check(reference, auto)
    _check(reference, youla)


@pytest.mark.parametrize("omega_a, inertia", [(0.1, 1e-3), (1.0, 1e3), (15.0, 1.0), (1e3, 1e-3), (1e4, 1e3)])
def test_paper_problem_default_youla_reaches_gamma_star(omega_a, inertia):
    # Eq. 21: gamma* = 3/omega_a^2, and |W(inf)| = gamma* bounds every proper controller from below.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = youla_synthesis(paper_problem(omega_a=omega_a, inertia_est=inertia))
    gamma_star = 3.0 / omega_a**2
    assert result.closed_loop_stable
    assert gamma_star * (1 - 1e-12) <= result.gamma <= gamma_star * (1 + PAPER_RTOL)


@pytest.mark.parametrize("omega_a", [0.1, 1.0, 15.0, 1e3, 1e4])
@pytest.mark.parametrize("inertia", [1e-3, 1.0, 1e3])
def test_paper_problem_default_synthesis_is_the_closed_form(omega_a, inertia):
    result = synthesize(paper_problem(omega_a=omega_a, inertia_est=inertia))
    assert result.method == "analytic" and result.methods_tried == ("analytic",)
    assert result.gamma == pytest.approx(3.0 / omega_a**2, rel=PAPER_RTOL)


def test_exported_realisation_is_the_certified_one():
    # What is printed or saved must be what was certified: the exported A, B, C, D are the controller's own.
    import numpy as np
    from hinfdesign.synthesis.result import certify
    import control
    result = synthesize(paper_problem(omega_a=1.0, inertia_est=1.0), method="riccati")
    exported = result.to_dict()
    for key, name in (("controller", "controller"), ("controller_reduced", None)):
        data = exported[key]
        system = result.controller if name else result.reduced.system
        np.testing.assert_array_equal(data["A"], np.asarray(system.A))
        rebuilt = control.ss(data["A"], data["B"], data["C"], data["D"])
        cert = certify(result.problem, rebuilt)
        assert cert.closed_loop_stable == (result.closed_loop_stable if name else
                                          result.certificate_reduced.closed_loop_stable)
        if cert.closed_loop_stable:
            assert cert.gamma == pytest.approx(result.gamma if name else result.certificate_reduced.gamma,
                                               rel=1e-9)
    assert math.isfinite(exported["gamma"])
