"""Saved designs: synth --save -> load -> the same controller, re-certified; results pickle and go to JSON."""

import json
import pickle

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem
from hinfdesign.synthesis.registry import synthesize
from hinfdesign.synthesis.result import certify
from studies.design_file import FORMAT, load_design, save_design
from studies.jsonio import dumps


@pytest.fixture(scope="module")
def lead_result():
    return synthesize(paper_problem(), method="analytic")


def test_round_trip_recertifies_to_the_stored_gamma(tmp_path, lead_result):
    """The certificate is recomputed from the file alone (plant, weights, A, B, C, D): same gamma."""
    path = save_design(lead_result, tmp_path / "lead.json")
    record = json.loads(path.read_text())
    assert record["format"] == FORMAT and record["inertia_est"] == pytest.approx(0.71)
    design = load_design(path)
    again = certify(design.problem(), design.controller)
    assert again.gamma == pytest.approx(record["gamma"], rel=1e-9)
    assert again.gamma == pytest.approx(3 / 15**2, rel=1e-9)  # gamma* = 3/omega_a^2 (Eq. 21)
    assert design.joint_controller().inertia_est == pytest.approx(0.71)


def test_own_plant_round_trip(tmp_path):
    problem = mixed_sensitivity_problem("1/(s*(s+2))", w1="(s/2+5)/(s+0.05)")
    result = synthesize(problem, method="youla", basis_size=6, basis_pole=20.0)
    design = load_design(save_design(result, tmp_path / "own.json", expressions={"plant": "1/(s*(s+2))"}))
    assert design.inertia_est is None and design.record["plant"]["expression"] == "1/(s*(s+2))"
    omega = np.geomspace(1e-2, 1e3, 50)
    original = np.array([complex(result.reduced.system(1j * w)) for w in omega]).ravel()
    loaded = np.array([complex(design.controller(1j * w)) for w in omega]).ravel()
    assert np.max(np.abs(loaded - original) / np.abs(original)) < 1e-12


@pytest.mark.parametrize("content, needle", [("{", "JSON"), ('{"format": "other"}', "format"),
                                             (json.dumps({"format": FORMAT}), "controller")])
def test_bad_files_name_the_problem(tmp_path, content, needle):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(InvalidArgumentError, match=needle):
        load_design(path)


def test_results_pickle_and_serialise(lead_result):
    again = pickle.loads(pickle.dumps(lead_result))
    assert again.gamma == lead_result.gamma
    assert np.allclose(again.controller.A, lead_result.controller.A)
    assert json.loads(dumps(lead_result.to_dict()))["gamma"] == pytest.approx(lead_result.gamma)


def test_a_stored_gamma_that_is_not_certified_is_refused_with_both_numbers(tmp_path, lead_result):
    """The paper's design (gamma* = 3/omega_a^2 = 0.0133333, Eq. 21) with its gamma edited to 1e-9 is refused."""
    path = save_design(lead_result, tmp_path / "lie.json")
    record = json.loads(path.read_text())
    record["gamma"] = 1e-9
    path.write_text(json.dumps(record))
    with pytest.raises(InvalidArgumentError) as info:
        load_design(path)
    message = str(info.value)
    assert "1e-09" in message and f"{3 / 15**2:.10g}" in message and info.value.value == str(path)


def test_load_certifies_within_the_stated_tolerance(tmp_path, lead_result):
    """A gamma stored a little off (half the tolerance) still loads; twice the tolerance does not."""
    from studies.design_file import GAMMA_RTOL

    path = save_design(lead_result, tmp_path / "near.json")
    record = json.loads(path.read_text())
    for factor, loads in ((1 + GAMMA_RTOL / 2, True), (1 + 2 * GAMMA_RTOL, False)):
        record["gamma"] = 3 / 15**2 * factor
        path.write_text(json.dumps(record))
        if loads:
            assert load_design(path).gamma == record["gamma"]
        else:
            with pytest.raises(InvalidArgumentError, match="relative tolerance"):
                load_design(path)
