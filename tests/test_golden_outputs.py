"""Every CLI JSON output in ``tests/golden`` keeps its schema and the numbers it can promise.

The files were recorded from the command line (``tests/golden/cases.py`` lists the commands). What is compared,
and to what tolerance, depends on where a number comes from:

- **Closed forms** (kinematics, allocations, the paper's lead and PID, their exact margins and stable inertia
  intervals): 1e-9 relative. They are formulas in double precision; a different BLAS moves them by a few ulps.
- **Certified norms of synthesised controllers** (``gamma``, ``gamma_lower``, ``worst_case_gamma``, ...): 1e-4
  relative, the accuracy the synthesis promises against its references (README; ``studies/bench/synthesis_suite``).
- **Where a maximum is** (the frequency of a peak, the worst inertia): 1e-4 relative. Near a smooth maximum the
  value changes with the square of the offset, so a maximum located to rtol in value is located only to about
  sqrt(rtol) in frequency; a certificate accurate to 1e-9 places its peak to a few 1e-5.
- **Simulations of closed-form controllers** (RMS and peak errors, forces): 1e-4 relative. The nonlinear joint has
  switching (Coulomb friction, saturation), so a round-off difference from another BLAS or CPU moves an RMS error
  by about 1e-6 relative; 1e-4 still catches every change of model, controller or trajectory.
- **What a solver happened to return**: a synthesised controller's realisation, its poles, the iteration history,
  diagnostics and notes, and simulations of synthesised controllers. Only their schema is compared (keys and
  types); these depend on the solver's path and on round-off, and the certified numbers above are what they
  promise. The closed loop's stability flags are compared exactly.

Timings and prose summaries are not compared. After a deliberate change, rewrite the files with
``python -m tests.golden.regenerate`` and say why in the commit.
"""

import fnmatch
import json
import math
import pathlib

import pytest

from tests.golden.cases import CASES, IGNORED_KEYS
from tests.golden.regenerate import run_case

HERE = pathlib.Path(__file__).parent / "golden"

CLOSED_FORM_RTOL = 1e-9
CERTIFIED_RTOL = 1e-4
SIMULATED_RTOL = 1e-4
ARGMAX_RTOL = 1e-4
SCHEMA = None

#: Keys under which everything depends on a solver's path (compared by schema only), by case pattern.
SOLVER_PATH_KEYS = {
    "synth_*": {"controller", "controller_reduced", "closed_loop_poles", "history", "notes", "options",
                "methods_tried", "starts", "levels", "solver_gamma", "solver_status", "peak_frequency",
                "gamma_gap", "gamma_excess", "reduction_error_bound", "order", "order_reduced", "gamma_reduced",
                "certificate_consistent", "certificate", "variant", "sampled", "full_order"},
    "robust_*": {"controller", "design_details", "worst_case_inertia", "worst_case_frequency_rad_s",
                 "worst_case_piece", "stable_inertia_ratios", "stable_inertia_intervals", "tracking", "notes"},
}

#: Keys of certified norms (compared to CERTIFIED_RTOL where they are not under a solver-path key).
CERTIFIED_KEYS = {"gamma", "gamma_lower", "gamma_analytic", "gamma_nominal", "worst_case_gamma"}

#: Keys that locate a maximum rather than state its value (compared to ARGMAX_RTOL).
ARGMAX_KEYS = {"peak_sensitivity_rad_s", "peak_frequency", "worst_case_frequency_rad_s", "worst_case_inertia"}

#: Cases whose numbers come from a simulation of closed-form controllers.
SIMULATED_CASES = {"simulate_*", "sweep_sim", "montecarlo", "compare", "robust_*"}

#: The closed-form baselines inside robust cases are compared as closed forms (their tracking as simulated).
CLOSED_FORM_SUBTREES = {"robust_*": "baselines"}


def _matches(name, patterns):
    return any(fnmatch.fnmatch(name, pattern) for pattern in patterns)


def _rule(case, keys):
    """The tolerance for a number reached through ``keys`` in ``case`` (SCHEMA: compare its type only)."""
    closed_form_subtree = any(fnmatch.fnmatch(case, p) and s in keys for p, s in CLOSED_FORM_SUBTREES.items())
    if not closed_form_subtree:
        for pattern, solver_keys in SOLVER_PATH_KEYS.items():
            if fnmatch.fnmatch(case, pattern) and solver_keys.intersection(keys):
                return SCHEMA
    if keys and keys[-1] in ARGMAX_KEYS:
        return ARGMAX_RTOL
    if keys and keys[-1] in CERTIFIED_KEYS:
        return CERTIFIED_RTOL
    if _matches(case, SIMULATED_CASES) and (not closed_form_subtree or "tracking" in keys):
        return SIMULATED_RTOL
    return CLOSED_FORM_RTOL


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _kind(value):
    """The JSON type of a value; numbers and the strict-JSON infinities ("inf") are one kind."""
    if _is_number(value) or value in ("inf", "-inf"):
        return "number"
    return type(value).__name__


def _differences(case, expected, actual, keys=()):
    path = "".join(f".{k}" if isinstance(k, str) else f"[{k}]" for k in keys)
    named = tuple(k for k in keys if isinstance(k, str))
    rule = _rule(case, named)
    if isinstance(expected, dict) and isinstance(actual, dict):
        for key in sorted((set(expected) | set(actual)) - IGNORED_KEYS):
            if key not in actual or key not in expected:
                yield f"{path}.{key}: {'missing' if key not in actual else 'unexpected'}"
            else:
                yield from _differences(case, expected[key], actual[key], (*keys, key))
    elif isinstance(expected, list) and isinstance(actual, list):
        if rule is SCHEMA:
            kinds = {_kind(v) for v in expected} | {_kind(v) for v in actual}
            if expected and actual and len(kinds) > 1 and not kinds <= {"number", "dict", "list"}:
                yield f"{path}: element kinds {sorted(kinds)}"
            for e, a in zip(expected[:1], actual[:1]):
                yield from _differences(case, e, a, (*keys, 0))
        elif len(expected) != len(actual):
            yield f"{path}: length {len(expected)} != {len(actual)}"
        else:
            for i, (e, a) in enumerate(zip(expected, actual)):
                yield from _differences(case, e, a, (*keys, i))
    elif rule is SCHEMA:
        if _kind(expected) != _kind(actual) or (isinstance(expected, bool) and expected != actual
                                                  and named[-1:] in (("closed_loop_stable",), ("stable",))):
            yield f"{path}: {expected!r} != {actual!r}"
        elif _is_number(actual) and not math.isfinite(actual):
            yield f"{path}: {actual!r} is not finite"
    elif _is_number(expected) and _is_number(actual):
        if not (expected == actual or math.isclose(expected, actual, rel_tol=rule, abs_tol=1e-300)):
            yield f"{path}: {expected!r} != {actual!r} (rtol {rule:g})"
    elif expected != actual:
        yield f"{path}: {expected!r} != {actual!r}"


def test_a_closed_form_number_is_compared_to_1e_9_and_a_realisation_by_schema():
    # The rules above, on hand-made values: a 1e-8 change of an allocation force is caught, a 1e-3 change of a
    # synthesised controller's matrix entry is not, a changed type or a missing key always is.
    assert list(_differences("allocate_two", {"forces": [1.0]}, {"forces": [1.0 + 1e-8]}))
    assert not list(_differences("allocate_two", {"forces": [1.0]}, {"forces": [1.0 + 1e-12]}))
    assert not list(_differences("synth_lmi", {"controller": {"A": [[1.0]]}}, {"controller": {"A": [[1.001]]}}))
    assert list(_differences("synth_lmi", {"controller": {"A": [[1.0]]}}, {"controller": {"A": "x"}}))
    assert list(_differences("synth_lmi", {"gamma": 1.0, "order": 3}, {"order": 3}))
    assert list(_differences("synth_lmi", {"gamma": 1.0}, {"gamma": 1.001}))
    assert not list(_differences("synth_lmi", {"gamma": 1.0}, {"gamma": 1.00001}))
    assert list(_differences("synth_lmi", {"closed_loop_stable": True}, {"closed_loop_stable": False}))


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_json_output_matches_the_golden_file(name):
    status, text = run_case(name)
    assert status == 0
    expected = json.loads((HERE / f"{name}.json").read_text())
    assert list(_differences(name, expected, json.loads(text)))[:10] == []
