"""Default lmi_synthesis on problems of the SISO mixed-sensitivity reference suite, against their published values.

Every problem is posed with default options (no omega0, no epsilon): the LMI picks its own frequency scales
(hinfdesign.synthesis.lmi.design). Reference values: closed forms where the optimum follows from
interpolation theory (derivation in each test), else the 2-Riccati bisection (Zhou, Doyle and Glover 1996,
Thm 17.1) of the suite, cross-checked by python-control's mixsyn (slycot SB10AD) and trusted to ~1e-6
relative unless stated. A certified gamma is the norm of a stabilising controller, so it may not lie below
the optimum by more than the reference's own accuracy.
"""

import warnings

import pytest

from hinfdesign.synthesis.lmi.design import lmi_synthesis
from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

# Issue 11's acceptance for the LMI: certified gamma within 1e-3 of the reference.
ACCEPTANCE = 1e-3

SP_PLANT = "200/((10*s+1)*(0.05*s+1)^2)"
SP_W1 = "(s/1.5+10)/(s+1e-3)"


def _check(problem, reference, *, below=1e-6, above=ACCEPTANCE):
    result = lmi_synthesis(problem)
    assert result.closed_loop_stable
    assert reference * (1 - below) <= result.gamma <= reference * (1 + above)
    return result


def test_skogestad_postlethwaite_example_2_11():
    # S&P, Multivariable Feedback Control 2nd ed., Example 2.11 (S/KS, M = 1.5, wB = 10, A = 1e-4, Wu = 1);
    # python-control's TestMixsyn.testSiso asserts 1.37 +- 0.01. Reference 1.3659258929 (bracket
    # [1.3659258919, 1.3659258929]; slycot 1.365925). Measured 2.4e-5 above.
    problem = mixed_sensitivity_problem(SP_PLANT, w1=SP_W1, w2="1")
    _check(problem, 1.3659258929)


def test_python_control_robust_siso_design_2_with_a_1e8_weight():
    # python-control examples/robust_siso.py, design 2: W1 = (s/sqrt(1.5)+10)^2/(s+1e-3)^2, so |W1(0)| = 1e8.
    # Reference 2.2082770846 (studies.bench.synthesis_suite, 2-Riccati bisection), trusted to 1e-4: the bracket
    # moves by 3e-5 with the coefficients' rounding, so the suite's expanded coefficients and the factored
    # expression are both checked. Without W1's states measured (hinfdesign.synthesis.lmi.weight_states)
    # Clarabel's minimum stopped at 4.8 times the reference and the certified gamma at 3.8 times; measured
    # 1.9e-5 (expanded) and 2.1e-5 (factored) above.
    reference = next(p for p in REFERENCE_PROBLEMS if p.name == "pc_robust_siso_design2_s_ks")
    factored = mixed_sensitivity_problem(SP_PLANT, w1=f"(s/{1.5 ** 0.5!r}+10)^2/(s+1e-3)^2", w2="1")
    for problem in (suite_problem(reference), factored):
        result = _check(problem, reference.reference_gamma, below=1e-4)
        assert result.outputs["formulation"] == "measured W1 states"


def test_rhp_zero_and_pole_biproper_plant_reaches_the_interpolation_optimum():
    # G = (s-3)/(s-1), W1 = (s/2+1)/(s+0.01): S = Bp St with Bp = (s-1)/(s+1) (S(1) = 0) and St(3) = 1/Bp(3) = 2,
    # so ||W1 S|| >= 2 |W1(3)| = 5/3.01, attained by S = 2 Bp W1(3)/W1 (S&P Thm 5.3; S(inf) finite as G is
    # biproper). Designed on the loop-shifted plant (D22 = -1). Measured 1.7e-5 above.
    problem = mixed_sensitivity_problem("(s-3)/(s-1)", w1="(s/2+1)/(s+0.01)")
    result = _check(problem, 5.0 / 3.01, below=1e-12)
    assert result.outputs["loop_shift_d22"] != 0.0


def test_rhp_zero_and_pole_strictly_proper_plant_approaches_the_infimum():
    # G = (s-3)/((s-1)(s+4)), same W1: the interior bound 5/3.01 > |W1(inf)| = 0.5, but the unique optimiser has
    # S(inf) = 6.64 != 1, impossible for a strictly proper G, so 5/3.01 is an infimum (never attained: every
    # certified gamma is strictly above it). The default LMI failed here (SolverError) at the problem's omega0.
    # Measured 3.2e-4 above.
    problem = mixed_sensitivity_problem("(s-3)/((s-1)*(s+4))", w1="(s/2+1)/(s+0.01)")
    result = _check(problem, 5.0 / 3.01, below=0.0)
    assert result.gamma > 5.0 / 3.01


def test_unstable_strictly_proper_plant_s_ks():
    # G = 1/((s-1)(0.1s+1)), W1 = S&P Example 2.11's weight, W2 = 0.1: reference 1.8251998542 (bracket
    # [1.8251998533, 1.8251998542]). Measured 1.5e-4 above.
    problem = mixed_sensitivity_problem("1/((s-1)*(0.1*s+1))", w1=SP_W1, w2="0.1")
    _check(problem, 1.8251998542)


def test_unstable_plant_s_ks_t_falls_back_to_balanced_weights():
    # G = 1/((s-1)(0.1s+1)), W1 = (s/1.5+10)/(s+1e-3), W2 = 0.1, W3 = (s+5)/(0.01s+50) (pole at 5000 rad/s):
    # reference 1.8314630572 (studies.bench.synthesis_suite, bracket [1.8314630563, 1.8314630572]). With W1's
    # states measured the reconstructions certify 5.4e-3 above the LMI's minimum, so the balanced formulation is
    # tried (hinfdesign.synthesis.lmi.design); measured 1.5e-4 above.
    reference = next(p for p in REFERENCE_PROBLEMS if p.name == "plant_unstable_s_ks_t")
    result = _check(suite_problem(reference), reference.reference_gamma, below=1e-5)
    assert result.outputs["formulations"] == ("measured W1 states", "balanced weights")
    assert result.outputs["formulation"] == "balanced weights"


# The whole suite (-m reference_suite): 1e-3 above the reference; above an infimum, approached only as a controller
# pole escapes to infinity, the 1e-2 for infima (the paper's b = 2.5 omega_a: measured 2.7e-3). Below: a
# peer's Riccati bracket is trusted to 1e-5, an interpolation optimum to the certificate's accuracy (1e-8 kept).
SUITE_ABOVE = {"attained": ACCEPTANCE, "peer": ACCEPTANCE, "infimum": 1e-2}
SUITE_BELOW = {"attained": 1e-8, "infimum": 1e-8, "peer": 1e-5}


@pytest.mark.reference_suite
@pytest.mark.parametrize("name", [p.name for p in REFERENCE_PROBLEMS])
def test_default_lmi_on_the_whole_reference_suite(name):
    reference = next(p for p in REFERENCE_PROBLEMS if p.name == name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        _check(suite_problem(reference), reference.reference_gamma, below=SUITE_BELOW[reference.reference_kind],
               above=SUITE_ABOVE[reference.reference_kind])
