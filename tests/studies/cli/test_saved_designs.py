"""End to end: synth --save -> design/analyze/simulate/sweep --controller-file -> export --format c, compiled."""

import json
import shutil
import subprocess

import control
import numpy as np
import pytest

from studies.cli.main import main


def _json(capsys, *argv):
    status = main([*argv, "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out)


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    path = tmp_path_factory.mktemp("design") / "lead.json"
    assert main(["synth", "--method", "analytic", "--save", str(path)]) == 0
    return path


def test_saved_lead_analyses_like_the_paper_controller(capsys, saved):
    """The saved Eq. 22 controller on the joint: phase margin atan(4/3) = 53.13 deg at omega_a = 15 (Sec. 4)."""
    out = _json(capsys, "design", "--controller-file", str(saved))
    assert out["phase_margin_deg"] == pytest.approx(np.degrees(np.arctan(4 / 3)), rel=1e-9)
    assert out["crossover_rad_s"] == pytest.approx(15.0, rel=1e-9)
    general = _json(capsys, "analyze", "--controller-file", str(saved))
    assert general["phase_margin_deg"] == pytest.approx(out["phase_margin_deg"], rel=1e-12)


def test_saved_design_simulates_and_sweeps_like_the_paper_controller(capsys, saved):
    argv = ["--trajectory", "sine", "--amplitude", "0.1", "--duration", "0.5", "--actuator", "ideal"]
    ours = _json(capsys, "simulate", "--controller-file", str(saved), *argv)
    paper = _json(capsys, "simulate", "--controller", "hinf", *argv)
    assert ours["rms_error_rad"] == pytest.approx(paper["rms_error_rad"], rel=1e-6)
    sweep = _json(capsys, "sweep", "--controllers", "hinf", "--controller-file", str(saved), "--points", "5",
                  "--frequencies", "50")
    assert sweep["controllers"]["lead"]["stable_inertia_ratios"] == sweep["controllers"]["hinf"]["stable_inertia_ratios"]


def test_export_json_matches_c2d(capsys, saved, tmp_path):
    out = tmp_path / "lead_tustin.json"
    _json(capsys, "export", str(saved), "--rate", "500", "--format", "json", "--out", str(out))
    record = json.loads(out.read_text())
    stored = json.loads(saved.read_text())["controller"]
    continuous = control.ss(*(stored[k] for k in ("A", "B", "C", "D")))
    reference = control.tf(control.c2d(continuous, 1 / 500, "tustin"))
    den = np.squeeze(reference.den[0][0])
    assert np.allclose(record["b"], np.squeeze(reference.num[0][0]) / den[0], rtol=1e-9, atol=0)
    assert np.allclose(record["a"], den / den[0], rtol=1e-9, atol=1e-15)
    # the first-order lead is one section, [b0 b1 0 1 a1 0] (scipy.signal's sos convention)
    assert np.allclose(record["sos"], [[*record["b"], 0.0, *record["a"], 0.0]], rtol=0, atol=0)


def test_export_prewarped_json_matches_c2d(capsys, saved, tmp_path):
    """--prewarp HZ is Tustin with the frequency 2 pi HZ pinned: control.c2d(..., prewarp_frequency=2 pi HZ)."""
    out = tmp_path / "lead_prewarped.json"
    _json(capsys, "export", str(saved), "--rate", "200", "--prewarp", "10", "--format", "json", "--out", str(out))
    record = json.loads(out.read_text())
    stored = json.loads(saved.read_text())["controller"]
    continuous = control.ss(*(stored[k] for k in ("A", "B", "C", "D")))
    reference = control.tf(control.c2d(continuous, 1 / 200, "tustin", prewarp_frequency=2 * np.pi * 10))
    den = np.squeeze(reference.den[0][0])
    assert record["prewarp_hz"] == 10.0
    assert np.allclose(record["b"], np.squeeze(reference.num[0][0]) / den[0], rtol=1e-9, atol=0)
    assert np.allclose(record["a"], den / den[0], rtol=1e-9, atol=1e-15)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_exported_header_compiles(capsys, saved, tmp_path):
    header = tmp_path / "lead.h"
    assert main(["export", str(saved), "--rate", "1000", "--format", "c", "--out", str(header)]) == 0
    (tmp_path / "main.c").write_text('#include "lead.h"\nint main(void)\n{\n    lead_state s;\n    lead_reset(&s);\n'
                                     "    return lead_step(&s, 0.0) == 0.0 && lead_step_sos(&s, 0.0) == 0.0 ? 0 : 1;\n}\n")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "drv"), str(tmp_path / "main.c")],
                   check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "drv")]).returncode == 0


README_PLANT, README_W1 = "1/(s*(s+2))", "(s/2+5)/(s+0.05)"


@pytest.fixture(scope="module")
def own_plant(tmp_path_factory):
    """The README's own-plant design, saved: (synth's JSON payload, the design file)."""
    path = tmp_path_factory.mktemp("own") / "d.json"
    import io
    from contextlib import redirect_stdout

    buffer = io.StringIO()
    with redirect_stdout(buffer):
        status = main(["synth", "--plant", README_PLANT, "--w1", README_W1, "--rate", "1000", "--save", str(path),
                       "--json"])
    assert status == 0
    return json.loads(buffer.getvalue()), path


def test_own_plant_comes_near_its_optimum(own_plant):
    """W1(inf) = 1/2 bounds the optimum from below (S(inf) = 1, strictly proper plant) and is its infimum;
    with the default options the design comes within 1e-2 of it (issue 11's tolerance for an infimum)."""
    out, _ = own_plant
    assert out["gamma_lower"] == pytest.approx(0.5, rel=1e-12)
    assert 0.5 <= out["gamma"] <= 0.5 * (1 + 1e-2)


def test_export_checks_the_sampled_loop_on_the_joint_plant(capsys, saved):
    """The analytic design's plant is the joint 1/(I s^2), I = 0.71: held by a ZOH it is T^2 (z + 1) / (2 I (z - 1)^2)
    (Franklin, Powell and Workman, Table 6.1); with the Tustin lead b(z)/a(z) the loop's poles are the roots of
    2 I (z - 1)^2 a(z) + T^2 (z + 1) b(z), whose largest modulus the export reports."""
    rate, inertia = 1000.0, 0.71
    out = _json(capsys, "export", str(saved), "--rate", str(rate), "--format", "json")
    b, a = np.asarray(out["discrete"]["b"]), np.asarray(out["discrete"]["a"])
    t = 1.0 / rate
    roots = np.roots(np.polyadd(np.polymul(2 * inertia * np.array([1.0, -2.0, 1.0]), a),
                                np.polymul(t**2 * np.array([1.0, 1.0]), b)))
    assert out["sampled_loop"]["stable"]
    assert out["sampled_loop"]["spectral_radius"] == pytest.approx(np.max(np.abs(roots)), rel=1e-9)


def test_readme_own_plant_sequence_exits_0_and_simulates_its_own_plant(capsys, own_plant, tmp_path):
    """README: synth --rate 1000 --save, then analyze, design, simulate and export at their defaults, each exit 0;
    simulate runs G = 1/(s^2 + 2 s) (not the joint), and the design's sampled loop at 1 kHz is stable."""
    _, path = own_plant
    analysis = _json(capsys, "analyze", "--controller-file", str(path))
    assert analysis["plant"]["den"] == [1.0, 2.0, 0.0] and analysis["stable"] is True
    # A type-1 loop (the plant's integrator) follows a step with no error: its step settles at 1.
    assert analysis["step"]["final_value"] == pytest.approx(1.0, rel=1e-9)
    assert main(["design", "--controller-file", str(path)]) == 0
    assert "designed for G = 1 / (s^2 + 2 s)" in capsys.readouterr().err  # analysed on the joint: said so
    status = main(["simulate", "--controller-file", str(path)])
    captured = capsys.readouterr()
    assert status == 0 and "designed for" not in captured.err  # its own plant: nothing to say
    assert "1 / (s^2 + 2 s)" in captured.out and "verdict" in captured.out
    out = _json(capsys, "simulate", "--controller-file", str(path))
    assert out["plant"]["den"] == [1.0, 2.0, 0.0] and out["plant"]["num"] == [1.0]
    if not out["sampled_loop"]["stable"]:
        assert out["verdict"] == "unstable" and out["sampled_loop"]["spectral_radius"] >= 1.0
    else:
        assert out["step"]["final_value"] == pytest.approx(1.0, rel=1e-6)
    assert out["sampled_loop"]["stable"]  # synth --rate 1000 kept the controller inside the loop's band
    header = tmp_path / "controller.h"
    assert main(["export", str(path), "--rate", "1000", "--format", "c", "--out", str(header)]) == 0
    assert "_step_sos" in header.read_text()


def test_design_of_a_file_names_it_once_with_its_own_estimate(capsys, saved):
    """The saved Eq. 22 lead (I_hat = 0.71, the joint's plant in the file): its name once, its own I_hat."""
    assert main(["design", "--controller-file", str(saved), "--inertia", "1.2"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("controller"))
    assert row.split()[1:3] == ["lead:", "order"] and row.replace(str(saved), "").count("lead") == 1
    assert "I = 1.2, I_hat = 0.71" in out and "stable I/I_hat" in out


def test_design_of_a_non_joint_file_has_no_estimate(capsys, own_plant):
    """A design for G = 1/(s^2 + 2 s) has no I_hat: none is printed, and its stable set is in kg m^2. Its lower
    edge is checked against the roots of I s^2 d_C + n_C (numpy.roots) on either side of it."""
    _, path = own_plant
    assert main(["design", "--controller-file", str(path)]) == 0
    text = capsys.readouterr().out
    row = next(line for line in text.splitlines() if line.startswith("controller"))
    assert row.split()[1:3] == ["d:", "order"] and row.replace(str(path), "").count("d:") == 1
    assert "I_hat =" not in text and "no I_hat" in text and "stable I (kg m^2)" in text
    out = _json(capsys, "design", "--controller-file", str(path))
    assert out["inertia_est"] is None and out["stable_inertia_ratios"] is None
    ((lo, hi),) = out["stable_inertias"]
    assert hi == "inf" and lo > 0
    num, den = np.asarray(out["num"]), np.asarray(out["den"])
    for inertia, stable in ((lo * 1.01, True), (lo * 0.99, False)):
        chi = np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], den), num)
        assert (np.max(np.roots(chi).real) < 0) == stable, inertia
