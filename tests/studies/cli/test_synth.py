"""Tests of ``jointdesign synth`` (studies.cli.commands.synth)."""

import json

import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.cli.main import main

# Issue 4 acceptance for the Youla method on the paper's problem.
GAMMA_RTOL = 1e-6


def _run(argv, capsys):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_youla_json_has_the_documented_fields(capsys):
    status, out, _ = _run(["synth", "--method", "youla", "--basis", "8", "--json"], capsys)
    assert status == 0
    payload = json.loads(out)
    for key in ("method", "gamma", "gamma_lower", "gamma_analytic", "closed_loop_stable", "order",
                "controller", "controller_reduced", "seconds"):
        assert key in payload
    for key in ("num", "den", "A", "B", "C", "D"):
        assert key in payload["controller"] and key in payload["controller_reduced"]
    assert payload["gamma_analytic"] == pytest.approx(3 / 15**2, rel=1e-15)  # Eq. 21
    assert payload["gamma"] == pytest.approx(payload["gamma_analytic"], rel=GAMMA_RTOL)
    assert payload["closed_loop_stable"] is True


def test_analytic_method_and_no_closed_form(capsys):
    status, out, _ = _run(["synth", "--method", "analytic", "--omega-a", "5", "--json"], capsys)
    assert status == 0 and json.loads(out)["gamma"] == pytest.approx(3 / 25, rel=1e-12)
    status, _, err = _run(["synth", "--method", "analytic", "--b-ratio", "2"], capsys)
    assert status == 1 and "improper controller" in err


def test_user_weights_have_no_analytic_gamma(capsys):
    status, out, _ = _run(["synth", "--basis", "4", "--b-ratio", "4", "--json"], capsys)
    payload = json.loads(out)
    assert status == 0 and payload["gamma_analytic"] is None


@pytest.mark.parametrize("argv, fragment", [
    (["synth", "--basis-pole", "-1"], "--basis-pole"),
    (["synth", "--w3", "1/s"], "imaginary-axis poles"),
    (["synth", "--w2", "s^2"], "proper"),
    (["synth", "--w1", "import os"], "expression"),
])
def test_bad_input_exits_2_with_one_line(argv, fragment, capsys):
    status, _, err = _run(argv, capsys)
    assert status == 2
    assert fragment in err and err.count("\n") == 1


@pytest.mark.parametrize("method", ["lmi", "riccati"])
def test_peer_methods_report_gamma_relative_to_closed_form(method, capsys):
    status, out, _ = _run(["synth", "--method", method, "--json"], capsys)
    payload = json.loads(out)
    assert status == 0 and payload["method"] == method
    assert payload["gamma_excess"] >= -1e-12  # never below gamma* (|W(inf)| bound)


def test_payload_states_the_certified_gap_to_the_lower_bound(capsys):
    # Paper's problem: S(inf) = 1 gives gamma >= |W(inf)| = 3/omega_a^2 (hinfdesign.synthesis.bounds); W has a
    # double pole at 0, so the bound is not claimed exact although Eq. 21 shows it is the optimum here.
    status, out, _ = _run(["synth", "--method", "youla", "--basis", "8", "--json"], capsys)
    payload = json.loads(out)
    assert status == 0
    assert payload["gamma_lower"] == pytest.approx(3 / 15**2, rel=1e-12)
    assert payload["gamma_gap"] == pytest.approx(payload["gamma"] / payload["gamma_lower"] - 1, rel=1e-12)
    assert 0 <= payload["gamma_gap"] < GAMMA_RTOL
    assert payload["gamma_lower_exact"] is False and "W1(inf)" in payload["gamma_lower_source"]


def test_basis_flag_bound_is_the_library_bound():
    from hinfdesign.synthesis.youla.design import MAX_BASIS_SIZE
    from studies.cli.main import build_parser

    parser = build_parser()
    assert parser.parse_args(["synth", "--basis", str(MAX_BASIS_SIZE)]).basis == MAX_BASIS_SIZE
    with pytest.raises(InvalidArgumentError, match="--basis"):
        parser.parse_args(["synth", "--basis", str(MAX_BASIS_SIZE + 1)])


# ---------------------------------------------------------------- lowest order, loop rate, forwarded options
DC_MOTOR_ARGS = ["--plant", "50/(s*(0.02*s+1))", "--w1", "(s/2+10)/(s+0.01)", "--w2", "0.1"]


def _ss_of(record):
    import control
    import numpy as np
    return control.ss(*(np.atleast_2d(np.asarray(record[key], dtype=float)) for key in "ABCD"))


@pytest.fixture(scope="module")
def dc_motor_at_1khz():
    import io
    from contextlib import redirect_stdout
    out = io.StringIO()
    with redirect_stdout(out):
        status = main(["synth", *DC_MOTOR_ARGS, "--rate", "1000", "--json"])
    return status, json.loads(out.getvalue())


def test_dc_motor_returns_a_low_order_controller_within_tolerance(dc_motor_at_1khz):
    # python-control's mixsyn on this problem (integrator moved to -1e-4) returns order 3: the order bound.
    status, payload = dc_motor_at_1khz
    assert status == 0
    assert payload["order_reduced"] <= 3 and payload["controller_reduced"]["order"] == payload["order_reduced"]
    assert payload["gamma_reduced"] <= payload["gamma"] * (1 + 1e-3)
    search = payload["order_search"]
    assert search["full_order"] == payload["order"] and search["full_gamma"] == payload["gamma"]
    assert search["within_tolerance"] is True and search["max_order"] == 3


def test_dc_motor_sampled_at_1khz_passes_an_independent_c2d_check(dc_motor_at_1khz):
    # ZOH plant and Tustin controller by control.c2d, the closed-loop poles and a dense unit-circle grid
    # (tests/hinfdesign/synthesis/test_sampled.py): stable, sampled gamma <= 1.05 x the continuous one.
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    from tests.hinfdesign.synthesis.test_sampled import independent_sampled_check
    status, payload = dc_motor_at_1khz
    import control
    s = control.tf("s")
    problem = mixed_sensitivity_problem(50 / (s * (0.02 * s + 1)), w1=(s / 2 + 10) / (s + 0.01), w2=0.1)
    stable, reference = independent_sampled_check(problem, _ss_of(payload["controller_reduced"]), 1000.0)
    assert stable and payload["sampled"]["stable"] is True and payload["rate_hz"] == 1000.0
    assert reference <= 1.05 * payload["gamma_reduced"]
    assert payload["gamma_sampled"] == pytest.approx(reference, rel=1e-6)
    assert payload["sampled"]["in_band"] is True  # every pole within 0.1 x Nyquist


def test_own_plant_without_rate_says_no_rate_was_checked(capsys):
    from studies.cli.commands.synth import text
    status, out, _ = _run(["synth", "--method", "riccati", *DC_MOTOR_ARGS, "--json"], capsys)
    payload = json.loads(out)
    assert status == 0 and payload["sampled"] is None and payload["rate_hz"] is None
    assert "no sample rate checked" in text(payload, None)


def test_the_joint_is_checked_at_the_simulators_rate_and_gets_eq_22(capsys):
    # Without --rate a design for the joint assumes 1 kHz; the paper's problem returns Eq. 22 (first order):
    # C = 0.71 * 15^2 / 3 * (s/5 + 1)/(s/45 + 1) = (479.25 s + 2396.25)/(s + 45).
    status, out, _ = _run(["synth", "--json"], capsys)
    payload = json.loads(out)
    assert status == 0 and payload["order_reduced"] == 1
    num, den = payload["controller_reduced"]["num"], payload["controller_reduced"]["den"]
    assert [n / den[0] for n in num] == pytest.approx([479.25, 2396.25], rel=1e-6)
    assert [d / den[0] for d in den] == pytest.approx([1.0, 45.0], rel=1e-6)
    assert payload["rate_hz"] == 1000.0 and payload["sampled"]["stable"] is True


def test_riccati_from_the_cli_is_riccati_from_the_api(capsys):
    # The CLI forwards only the options given: no --rho unless asked (the suite's lightly damped S/KS problem,
    # whose peer reference is 0.6222624183, python-control/slycot).
    from hinfdesign import synthesize
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    import control
    s = control.tf("s")
    argv = ["--plant", "1/(s^2+0.02*s+1)", "--w1", "(s/2+0.5)/(s+5e-4)", "--w2", "0.1"]
    status, out, _ = _run(["synth", "--method", "riccati", *argv, "--json"], capsys)
    payload = json.loads(out)
    api = synthesize(mixed_sensitivity_problem(1 / (s**2 + 0.02 * s + 1), w1=(s / 2 + 0.5) / (s + 5e-4), w2=0.1),
                     method="riccati")
    assert status == 0
    assert payload["gamma"] == pytest.approx(api.gamma, rel=1e-9)
    assert payload["gamma"] == pytest.approx(0.6222624183, rel=1e-4)


@pytest.mark.parametrize("argv, fragment", [
    (["synth", "--gamma-tol", "0"], "--gamma-tol"),
    (["synth", "--rate", "-5"], "--rate"),
])
def test_bad_tolerance_or_rate_exits_2(argv, fragment, capsys):
    status, _, err = _run(argv, capsys)
    assert status == 2 and fragment in err and err.count("\n") == 1


@pytest.mark.parametrize("argv, message", [
    # a pole written at s = 1 is reported at s = 1 rad/s (not in the synthesis's scaled frequency)
    (["--w1", "1/(s-1)"], "--w1='1/(s-1)' is invalid: must be a weight with no open right-half-plane poles "
                          "(it has a pole at s = 1 rad/s)"),
    (["--plant", "1/(s*(s+2))", "--w1", "(s/2+5)/(s-0.05)"], "--w1='(s/2+5)/(s-0.05)' is invalid: must be a weight "
                                                           "with no open right-half-plane poles (it has a pole at s = "
                                                           "0.05 rad/s)"),
    (["--w3", "s"], "--w3='s' is invalid: must be a proper transfer function"),
    (["--w1", "1/(s^2+1)"], "--w1='1/(s^2+1)' is invalid: must be a weight whose imaginary-axis poles are poles of "
                            "the plant"),
    (["--w1", "1/(s^2+4)"], "(it has poles at +2j, -2j rad/s)"),  # s^2 + 4 = (s - 2j)(s + 2j), unscaled
    (["--w1", "s 2"], "--w1='s 2' is invalid"),
])
def test_refusals_quote_the_typed_expression_and_unscaled_values(argv, message, capsys):
    status, _, err = _run(["synth", "--method", "riccati", *argv], capsys)
    assert status == 2 and err.count("\n") == 1
    assert message in err


def test_library_names_a_right_half_plane_weight_pole_in_rad_s():
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem

    # 1/(s^2 - 2 s + 5): poles 1 +- 2j by the quadratic formula.
    with pytest.raises(InvalidArgumentError, match=r"^w2='poles at s = 1\+2j, 1-2j rad/s' is invalid"):
        mixed_sensitivity_problem("1/s^2", w1="1/(s+1)", w2="1/(s^2-2*s+5)")


def test_a_malformed_expression_is_refused_before_python_control_loads():
    # issue 19: a bad argument is refused before the numerical stack is imported (checked by the import graph,
    # in a fresh interpreter, not by timing)
    import subprocess
    import sys

    code = ("import sys\nfrom studies.cli.main import main\nstatus = main(['synth', '--plant', '1/(s'])\n"
            "print(status, 'control' in sys.modules, 'cvxpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split()[-3:] == ["2", "False", "False"]
    assert "--plant" in out.stderr and "position 2" in out.stderr
