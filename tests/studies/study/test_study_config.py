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
