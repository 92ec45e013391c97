"""Tests of ``jointdesign bench synth --suite`` (studies.bench.synth.suite_rows) without running the peers."""

import control
import numpy as np
import pytest

from studies.bench import synth
from studies.bench.peers import PeerResult
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

# interp_rhp_pole_strictly_proper_s: G = 1/(s-1), W1 = (s/2+1)/(s+0.01); C = (3.99 s + 2.01)/(s + 0.01) closes
# 1 + G C = (s+1)(s+2)/((s-1)(s+0.01)), so S = (s-1)(s+0.01)/((s+1)(s+2)) and W1 S = (s-1)/(2(s+1)), all-pass times
# 1/2: |W1 S| = 0.5 = |W1(inf)| at every frequency, the reference (S(inf) = 1 bound, suite derivation).
NAME = "interp_rhp_pole_strictly_proper_s"
REFERENCE = {p.name: p for p in REFERENCE_PROBLEMS}[NAME]


def _fake_peer(plant, w1, w2, w3, *, timeout):
    system = control.ss(control.tf([3.99, 2.01], [1.0, 0.01]))
    matrices = tuple(tuple(map(tuple, np.asarray(m))) for m in (system.A, system.B, system.C, system.D))
    return PeerResult(peer="fake", status="ok", message="", gamma_reported=123.0, a=matrices[0], b=matrices[1],
                      c=matrices[2], d=matrices[3], seconds=0.0)


def test_peer_gamma_is_the_toolkits_certificate_of_its_controller():
    row = synth._peer_row(REFERENCE, suite_problem(REFERENCE), _fake_peer, 1.0)
    assert row["stable"] and row["gamma_reported"] == 123.0
    assert row["excess"] == pytest.approx(0.0, abs=1e-6)  # the controller attains the reference 0.5


def test_suite_rows_report_each_method_against_the_reference():
    rows = synth.suite_rows(names={NAME}, peers=False, methods=("youla",))
    assert [row["problem"] for row in rows] == [NAME]
    assert 0.0 <= rows[0]["youla_excess"] <= 1e-4 and rows[0]["youla_s"] > 0


def test_a_baseline_checkout_is_timed_on_the_same_problem_in_a_child(tmp_path):
    # The current checkout as its own baseline: the child runs the same default synthesize on the same problem, so
    # its certified gamma is this process's (0.5, the all-pass reference above), to the certificate's accuracy.
    import pathlib

    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.synthesis.registry import synthesize

    root = pathlib.Path(synth.__file__).resolve().parents[2]
    rows = synth.baseline_rows(root, [NAME, "no_such_problem"])
    assert set(rows) == {NAME} and rows[NAME]["s"] > 0
    assert rows[NAME]["gamma"] == pytest.approx(synthesize(suite_problem(REFERENCE)).gamma, rel=1e-9)
    with pytest.raises(InvalidArgumentError, match="baseline"):
        synth.baseline_rows(tmp_path, [NAME])
