"""CLI tests of ``jointdesign design``: strict JSON, exit statuses, one-line errors."""

import json
import math
import subprocess
import sys

import pytest

from studies.cli.main import main


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_hinf_design_json(capsys):
    status, out, err = _run(capsys, "design", "--controller", "hinf", "--json")
    assert status == 0
    payload = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    # Eq. (22) with I_hat = 0.71, omega_a = 15: C = 0.71*225/3 (3 s/15 + 1)/(s/45 + 1).
    assert payload["num"] == pytest.approx([0.71 * 225 / 3 * 3 / 15, 0.71 * 225 / 3])
    assert payload["den"] == pytest.approx([1 / 45, 1.0])
    assert payload["phase_margin_deg"] == pytest.approx(math.degrees(math.atan(4 / 3)), rel=1e-9)
    assert payload["gain_margin_db"] == "inf" and payload["gain_margin_lower_db"] == "-inf"
    assert payload["crossover_rad_s"] == pytest.approx(15.0)
    assert payload["stable_inertia_ratios"] == [[0.0, "inf"]]
    for key in ("controller", "peak_sensitivity"):
        assert key in payload


def test_pid_design_json_and_inertia(capsys):
    status, out, _ = _run(capsys, "design", "--controller", "pid", "--inertia", "7.1", "--json")
    payload = json.loads(out)
    assert status == 0 and payload["stable"] is False  # rho = 10 beyond the Routh bound 7.84
    assert payload["stable_inertia_ratios"][0][1] == pytest.approx(28 * 280 / 1000)


@pytest.mark.parametrize("argv,needle", [
    (["design", "--inertia-est", "-1"], "--inertia-est"),
    (["design", "--inertia", "nan"], "--inertia"),
    (["design", "--omega-a", "0"], "--omega-a"),
    (["design", "--controller", "lqr"], "--controller"),
    (["design", "--bogus"], "--bogus"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, needle):
    status, out, err = _run(capsys, *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err and "Traceback" not in err


def test_module_entry_point_and_version():
    result = subprocess.run([sys.executable, "-m", "studies", "--version"], capture_output=True, text=True)
    assert result.returncode == 0 and result.stdout.startswith("jointdesign ")


def test_sharp_peak_at_a_huge_inertia_is_certified_without_a_note(capsys):
    """At I = 3e9 the lead's loop has a pole pair of damping ~1e-5 near sqrt(53.25/3e9) = 1.33e-4 rad/s, a peak
    |S| ~ 4e4 far narrower than any seed grid's spacing. A grid that under-samples it lies below the peak, which
    is no disagreement with the Hamiltonian certificate: no note. The peak is checked against |S(jw)| =
    |I s^2 d_C / (I s^2 d_C + n_C)| maximised in 40-digit mpmath (scipy's bounded search in log w)."""
    import mpmath
    import scipy.optimize

    inertia = 3e9
    status, out, err = _run(capsys, "design", "--inertia", str(inertia), "--json")
    assert status == 0 and "disagree" not in err and "note" not in err, err
    payload = json.loads(out)
    num, den = payload["num"], payload["den"]

    def minus_sensitivity(log_w):
        with mpmath.workdps(40):
            s = mpmath.mpc(0, mpmath.e ** mpmath.mpf(log_w))
            p = inertia * s**2 * mpmath.polyval([mpmath.mpf(c) for c in den], s)
            return -float(abs(p / (p + mpmath.polyval([mpmath.mpf(c) for c in num], s))))

    centre = math.log(math.sqrt(num[-1] / (den[-1] * inertia)))
    best = scipy.optimize.minimize_scalar(minus_sensitivity, bounds=(centre - 0.05, centre + 0.05),
                                          method="bounded", options={"xatol": 1e-12})
    assert payload["peak_sensitivity"] == pytest.approx(-best.fun, rel=1e-6)
    assert payload["peak_sensitivity_rad_s"] == pytest.approx(math.exp(best.x), rel=1e-5)
