"""Study files: one-to-one mapping onto dataclasses, and errors that name the key and its line."""

import pytest

from studies.study.config import PAPER_STUDY_PATH, StudyFileError, load_study, parse_study


def test_paper_study_file_loads_with_and_without_quick():
    full = load_study(PAPER_STUDY_PATH)
    quick = load_study(PAPER_STUDY_PATH, quick=True)
    assert [c.name for c in full.controllers] == ["hinf", "pid", "pd"]
    assert full.inertia.estimate == 0.71  # Section 5
    assert quick.allocation.angles < full.allocation.angles


@pytest.mark.parametrize("text,needle", [
    ("[sweep]\npoints = -1\n", "line 2: sweep.points=-1"),
    ("[sweep]\n\nfoo = 1\n", "line 3: unknown key sweep.foo"),
    ("[bogus]\n", "line 1: unknown table [bogus]"),
    ("[sweep\n", "invalid TOML"),
    ("[simulation]\nactuator = 'magic'\n", "line 2: simulation.actuator='magic'"),
    ("[[controllers]]\nname = 'a'\n[[controllers]]\nname = 'a'\n", "distinct"),
    ("[study]\nsections = ['loops', 'nope']\n", "study.sections='nope'"),
    ("[allocation]\ntorque_Nm = 'ten'\n", "allocation.torque_Nm must be float"),
])
def test_invalid_files_name_key_and_line(text, needle):
    with pytest.raises(StudyFileError) as info:
        parse_study(text)
    assert needle in str(info.value)
    assert isinstance(info.value, ValueError)


def test_missing_file():
    with pytest.raises(StudyFileError, match="cannot be read"):
        load_study("/nonexistent/study.toml")


def test_paper_toml_documents_every_key_and_names_existing_files():
    # paper.toml is the reference of the study file: every field of every table's dataclass is named in it,
    # and every file it points to exists.
    import dataclasses
    import re

    from studies.study.config import StudyConfig

    text = PAPER_STUDY_PATH.read_text()
    root = PAPER_STUDY_PATH.parents[1]
    for table in dataclasses.fields(StudyConfig):
        if table.name in ("source", "source_text"):
            continue
        assert re.search(rf"^#? ?\[\[?{table.name}\]?\]", text, re.M), table.name
        spec = table.type if isinstance(table.type, type) else None
        default = getattr(StudyConfig(), table.name)
        cls = type(default[0]) if isinstance(default, tuple) else type(default)
        for field in dataclasses.fields(spec or cls):
            assert re.search(rf"\b{field.name}\b", text), f"{table.name}.{field.name}"
    for path in re.findall(r"\b((?:studies|allocation|hinfdesign)/[\w/]+\.py)\b", text):
        assert (root / path).is_file(), path
    for kind in ("analytic", "pid", "pd", "synthesis", "file"):
        assert re.search(rf'^#? ?kind = "{kind}"', text, re.M), kind


def test_paper_study_maps_its_controllers_to_the_paper_roles():
    config = load_study(PAPER_STUDY_PATH)
    assert {c.role: c.name for c in config.controllers} == {"h-infinity": "hinf", "servo": "pid", "baseline": "pd"}


def test_a_synthesis_controller_takes_w1_w2_w3_and_its_own_plant():
    # The problem the controller is designed for is the one written: G = 1/(s (s + 3)), W1, W2 and W3 as given.
    from studies.study.controllers import build_controllers

    config = parse_study('[[controllers]]\nname = "own"\nkind = "synthesis"\nbasis = 4\n'
                         'w1 = "(s/2+1)/(s+0.01)"\nw2 = "0.1"\nw3 = "(s/20)/(s/2000+1)"\nplant = "1/(s*(s+3))"\n')
    problem = build_controllers(config)["own"].design.problem
    assert list(problem.plant.den[0][0]) == [1.0, 3.0, 0.0]
    assert float(problem.w2.num[0][0][-1] / problem.w2.den[0][0][-1]) == pytest.approx(0.1)
    assert list(problem.w3.num[0][0] / problem.w3.den[0][0][-1]) == pytest.approx([1 / 20, 0.0])
    assert list(problem.w1.den[0][0]) == pytest.approx([1.0, 0.01])


def test_an_improper_weight_names_its_controller_and_line():
    from studies.study.controllers import build_controllers

    config = parse_study('[[controllers]]\nname = "a"\nkind = "pd"\n[[controllers]]\nname = "own"\n'
                         'kind = "synthesis"\nw3 = "s/20"\n', source="w.toml")
    with pytest.raises(StudyFileError, match=r"w.toml, line 5: controller 'own' cannot be designed: w3="):
        build_controllers(config)
