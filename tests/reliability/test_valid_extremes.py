"""Valid extreme inputs: the command succeeds and its answer agrees with an independent computation.

References: the moment arms by complex-step differentiation of the law of
cosines (Eqs. 1-2, ``rho_1 = sqrt(lambda^2 + r^2 - 2 lambda r cos gamma)``,
lambda = r + k), and the 2-norm-least forces for tau = J^T f in closed form,
f = J tau / |J|^2 (Sec. 3.1); the closed loop's characteristic polynomial
rho I_hat s^2 den_C(s) + num_C(s) (Eq. 11 with C = num_C / den_C) and its
roots; |S(j w)| = 1 / |1 + C(j w) / (I (j w)^2)| evaluated directly; the
closed-form optimum gamma* = 3 / omega_a^2 of Eq. 22 as a lower bound on any
certified gamma.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from tests.reliability.harness import run

R, K, PSI = 0.05, 0.20, np.pi / 2  # the default geometry (allocation.kinematics.DEFAULT_GEOMETRY)
LAM = R + K
H = 1e-30  # complex step: derivative exact to round-off, no subtraction


def _arms(gamma):
    g = np.asarray(gamma, dtype=complex) + 1j * H
    rho1 = np.sqrt(LAM**2 + R**2 - 2 * LAM * R * np.cos(g))
    rho2 = np.sqrt(LAM**2 + R**2 - 2 * LAM * R * np.cos(PSI - g))
    return np.stack([rho1.imag / H, rho2.imag / H], axis=-1)


def _least_forces(gamma, tau):
    j = _arms(gamma)
    return j * (np.asarray(tau)[..., None] / np.sum(j * j, axis=-1, keepdims=True))


@pytest.mark.parametrize("angle, torque", [(0.3, 1e-150), (0.3, 1e-12), (0.3, -250.0), (np.pi, 1.0),
                                           (PSI - np.pi + 1e-9, 5.0), (1.0, 0.0)])
def test_allocate_extreme_point_matches_least_norm_forces(angle, torque, capsys):
    answer = run(["allocate", "--angle", repr(angle), "--torque", repr(torque), "--json"], capsys)
    assert answer.status == 0 and answer.err == "", answer.err
    forces = np.asarray(answer.json()["forces"])
    expected = _least_forces(angle, torque)
    scale = abs(torque) / np.linalg.norm(_arms(angle))
    np.testing.assert_allclose(forces, expected, rtol=1e-12, atol=1e-12 * scale)


def test_allocate_large_trajectory_file_matches_least_norm_forces(tmp_path, capsys):
    rng = np.random.default_rng(12)
    n = 20_000
    gamma = rng.uniform(PSI - np.pi + 0.01, np.pi - 0.01, n)
    tau = rng.uniform(-50, 50, n)
    source, target = tmp_path / "angles.csv", tmp_path / "forces.csv"
    with source.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["angle", "torque"])
        writer.writerows(zip(gamma.tolist(), tau.tolist()))
    answer = run(["allocate", "--angles", source, "--out", target, "--json"], capsys)
    assert answer.status == 0 and answer.json()["samples"] == n
    with target.open() as handle:
        rows = list(csv.DictReader(handle))
    forces = np.array([[float(r["f1"]), float(r["f2"])] for r in rows])
    expected = _least_forces(gamma, tau)
    scale = np.abs(tau) / np.linalg.norm(_arms(gamma), axis=-1)
    assert np.all(np.abs(forces - expected) <= 1e-9 * scale[:, None] + 1e-9)


def test_design_at_a_huge_inertia_reports_a_peak_it_attains_and_warns_in_one_line(capsys):
    answer = run(["design", "--inertia", "1e9", "--json"], capsys)
    assert answer.status == 0
    assert len(answer.err_lines) <= 1 and "Traceback" not in answer.err and ".py:" not in answer.err
    data = answer.json()
    num, den, w = np.asarray(data["num"]), np.asarray(data["den"]), data["peak_sensitivity_rad_s"]

    def s_mag(omega):
        s = 1j * np.asarray(omega)
        return np.abs(1.0 / (1.0 + np.polyval(num, s) / np.polyval(den, s) / (1e9 * s**2)))

    assert s_mag(w) == pytest.approx(data["peak_sensitivity"], rel=1e-6)
    assert s_mag(w * (1 - 1e-4)) < s_mag(w) and s_mag(w * (1 + 1e-4)) < s_mag(w)
    if answer.err_lines:
        assert answer.err_lines[0].startswith("jointdesign: note: ") and data["notes"]


@pytest.mark.parametrize("controller", ["pd", "pid", "hinf"])
def test_sweep_at_its_smallest_grid_matches_the_characteristic_roots(controller, capsys):
    sweep = run(["sweep", "--points", "2", "--frequencies", "10", "--controllers", controller, "--json"], capsys)
    design = run(["design", "--controller", controller, "--json"], capsys)
    assert sweep.status == 0 and design.status == 0
    entry = sweep.json()["controllers"][controller]
    num, den = np.asarray(design.json()["num"]), np.asarray(design.json()["den"])
    for ratio, stable in zip(entry["ratios"], entry["stable"]):
        chi = np.polyadd(np.polymul([ratio * 0.71, 0.0, 0.0], den), num)
        assert stable == bool(np.all(np.roots(chi).real < 0)), ratio


def test_synth_with_the_smallest_basis_is_certified_above_the_closed_form(capsys):
    answer = run(["synth", "--basis", "1", "--json"], capsys)
    assert answer.status == 0, answer.err
    data = answer.json()
    assert data["closed_loop_stable"]
    assert data["gamma"] >= (3.0 / 15.0**2) * (1 - 1e-9)  # Eq. 22's optimum bounds every controller


def test_simulate_with_two_samples_and_the_largest_seed(capsys):
    answer = run(["simulate", "--duration", "0.002", "--seed", str(2**63 - 1), "--json"], capsys)
    assert answer.status == 0, answer.err
    assert answer.json()["samples"] == 2  # duration x rate = 0.002 s x 1000 Hz


def test_seed_does_not_matter_without_noise(capsys):
    # The seed only drives the sensor noise (--noise 0 by default): results must not depend on it.
    a = run(["simulate", "--duration", "0.05", "--seed", "0", "--json"], capsys).json()
    b = run(["simulate", "--duration", "0.05", "--seed", str(2**63 - 1), "--json"], capsys).json()
    assert a["rms_error_rad"] == b["rms_error_rad"] and a["max_error_rad"] == b["max_error_rad"]


def test_montecarlo_with_one_sample(capsys):
    answer = run(["montecarlo", "--samples", "1", "--duration", "0.01", "--executor", "serial", "--no-progress",
                  "--controllers", "pd", "--json"], capsys)
    assert answer.status == 0, answer.err
    data = answer.json()
    assert data["samples"] == 1 and data["summary"]["pd"]["stable_fraction"] in (0.0, 1.0)


def test_robust_with_no_simulation_points_is_accepted(capsys):
    from studies.cli.main import build_parser
    from studies.robust_study import _require_simulation_fits

    # The check alone (the design itself takes seconds): 0 and the limit pass, one more does not.
    _require_simulation_fits(0)
    from studies.robust_study import MAX_SIMULATE_POINTS
    _require_simulation_fits(MAX_SIMULATE_POINTS)
    args = build_parser().parse_args(["robust", "--inertia-range", "0.5:1", "--simulate-points", "0"])
    assert args.simulate_points == 0
