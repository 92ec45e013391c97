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
