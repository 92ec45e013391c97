"""The status table against the solvers' own lists of statuses (cvxpy.settings, DAQP's constants.h)."""

import cvxpy as cp
import cvxpy.settings as cps
import pytest

from hinfdesign.solver_status import (ACCEPTED, DAQP_FLAGS, FAILED, NOTED, STATUS_TABLE, daqp_status,
                                      is_accepted, is_infeasible, verdict)


def test_every_cvxpy_status_has_a_verdict():
    # cvxpy's own partition: statuses with a solution, infeasible-or-unbounded ones, errors.
    statuses = set(cps.SOLUTION_PRESENT) | set(cps.INF_OR_UNB) | set(cps.ERROR)
    assert statuses <= set(STATUS_TABLE)
    # only cvxpy's full-accuracy status is accepted outright; no solution present is never accepted
    assert {s for s in statuses if verdict(s) == ACCEPTED} == {cp.OPTIMAL}
    assert {verdict(s) for s in set(cps.INF_OR_UNB) | set(cps.ERROR)} == {FAILED}


def test_every_daqp_flag_has_a_verdict():
    # DAQP's constants.h: flags 1..4 are its "solved" family, negative flags failures.
    assert {daqp_status(f) for f in DAQP_FLAGS} <= set(STATUS_TABLE)
    assert [f for f in DAQP_FLAGS if verdict(daqp_status(f)) == ACCEPTED] == [1]
    assert all(verdict(daqp_status(f)) == FAILED for f in DAQP_FLAGS if f < 0)
    assert daqp_status(99) == "exit flag 99" and verdict(daqp_status(99)) == FAILED


@pytest.mark.parametrize("status, strict, lenient", [
    (cp.OPTIMAL, True, True), (cp.OPTIMAL_INACCURATE, False, True), ("optimal inexact", False, True),
    (cp.INFEASIBLE, False, False), (cp.USER_LIMIT, False, False), ("exception", False, False),
    ("a status nobody knows", False, False)])
def test_strict_and_lenient_acceptance(status, strict, lenient):
    assert is_accepted(status, strict=True) is strict
    assert is_accepted(status) is lenient
    assert verdict(status) in (ACCEPTED, NOTED, FAILED)


def test_infeasible_statuses():
    assert is_infeasible(cp.INFEASIBLE) and is_infeasible(cp.INFEASIBLE_INACCURATE)
    assert is_infeasible(daqp_status(-1))
    assert cps.INF_OR_UNB[-1] == "infeasible_or_unbounded"
    assert not is_infeasible(cp.UNBOUNDED) and not is_infeasible(cps.INF_OR_UNB[-1])
