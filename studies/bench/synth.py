"""H-infinity synthesis methods on the paper's problem: time and gamma/gamma* - 1, side by side.

``jointdesign bench synth`` times the closed form (Eq. 22), the Youla SOCP and
KYP formulations, the full-order LMI and the control.hinfsyn peer in one run
(interleaved repetitions, medians), each certified on the exact problem, and
with ``--table`` adds the convergence table (basis size and Laguerre pole
for Youla; epsilon and back-off for the LMI; epsilon and rho for Riccati).

With ``--suite`` it runs the reference suite instead
(:mod:`studies.bench.synthesis_suite`): per problem, each method's certified
gamma over the reference value minus 1 and its time, beside python-control's
``mixsyn`` (in a killable subprocess) and GNU Octave's ``mixsyn`` (when
``octave-cli`` exists), each peer's gamma re-certified by
:func:`~hinfdesign.synthesis.result.certify` on the controller it returned
(:mod:`studies.bench.peers`); the peer's own gamma is shown beside it, not used.
"""

from __future__ import annotations

import math
import time
import warnings


__all__ = ["run", "convergence_table", "suite_rows", "baseline_rows"]

#: Methods of the suite benchmark, each through ``synthesize``.
SUITE_METHODS = ("auto", "youla", "lmi", "riccati")


def _methods(problem, omega_a: float, inertia: float):
    from hinfdesign.paper.analytic import lead_controller
    from hinfdesign.synthesis.registry import synthesize
    from hinfdesign.synthesis.result import certify

    return {
        "analytic (Eq. 22, certified)": lambda: certify(problem, lead_controller(omega_a, inertia)).gamma,
        "youla-socp N=16": lambda: synthesize(problem, method="youla", basis_size=16).gamma,
        "youla-kyp N=8": lambda: synthesize(problem, method="youla", basis_size=8, formulation="kyp").gamma,
        "lmi eps=0.1": lambda: synthesize(problem, method="lmi", epsilon=0.1).gamma,
        "riccati eps=1e-3 rho=1e-3": lambda: synthesize(problem, method="riccati", epsilon=1e-3, rho=1e-3).gamma,
    }


def convergence_table(problem, gamma_star: float, omega_a: float) -> list[dict]:
    """Rows of (method, setting, gamma/gamma* - 1, order, reduced order, seconds); failures are rows too.

    Parameters
    ----------
    problem : MixedSensitivityProblem
        The paper's problem.
    gamma_star : float
        Its optimum |W(inf)| (Eq. 21).
    omega_a : float
        The weight's corner (rad/s), which sets the basis poles tried.

    Returns
    -------
    list of dict
    """
    from hinfdesign.synthesis.registry import synthesize

    runs = []
    for size in (2, 4, 8, 16, 32):
        for pole in (omega_a, 40.0 * omega_a / 15.0, 10 * omega_a):
            runs.append(("youla-socp", f"N={size} pole={pole:.4g}",
                         lambda s=size, q=pole: synthesize(problem, method="youla", basis_size=s, basis_pole=q)))
    for size in (4, 8, 16):
        runs.append(("youla-kyp", f"N={size} pole=omega0", lambda s=size: synthesize(
            problem, method="youla", basis_size=s, formulation="kyp")))
    for eps in (1e-1, 1e-2, 1e-3):
        for backoff in (1e-2, 1e-3):
            runs.append(("lmi", f"eps={eps:g} backoff={backoff:g}",
                         lambda e=eps, b=backoff: synthesize(problem, method="lmi", epsilon=e, backoff=b)))
    for eps in (1e-1, 1e-2, 1e-3):
        for rho in (1e-1, 1e-2, 1e-3):
            runs.append(("riccati", f"eps={eps:g} rho={rho:g}",
                         lambda e=eps, r=rho: synthesize(problem, method="riccati", epsilon=e, rho=r, timeout=20.0)))
    return _table_rows(runs, lambda r: {
        "excess": r.gamma / gamma_star - 1, "reduced_excess": r.certificate_reduced.gamma / gamma_star - 1,
        "solver_excess": r.solver_gamma / gamma_star - 1, "order": r.order, "order_reduced": r.reduced.order,
        "stable": r.closed_loop_stable}, failed={"excess": math.nan})


def _table_rows(runs, record, *, failed: dict) -> list[dict]:
    """One row per (method, setting, design function); a design that fails is a row with its error."""
    from hinfdesign.errors import JointDesignError

    rows = []
    for method, setting, fn in runs:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                started = time.perf_counter()
                result = fn()
                seconds = time.perf_counter() - started
                rows.append({"method": method, "setting": setting, **record(result), "seconds": seconds})
            except JointDesignError as exc:
                rows.append({"method": method, "setting": setting, **failed, "error": str(exc)})
    return rows


MIXED_W2 = "0.01/25.5*(s/300+1)/(s/3000+1)"  # effort normalised by 510 N x 0.05 m
MIXED_W3 = "0.2*(s/300+1)^2/(s/3000+1)^2"  # actuator roll-off (force loops at 314-628 rad/s)


def mixed_table(omega_a: float, inertia: float) -> list[dict]:
    """Certified gamma of each method on the mixed-sensitivity case, relative to the best lower bound.

    Parameters
    ----------
    omega_a : float
        The weight's corner (rad/s).
    inertia : float
        I_hat of the plant.

    Returns
    -------
    list of dict
    """
    from hinfdesign.synthesis.problem import paper_problem
    from hinfdesign.synthesis.registry import synthesize

    problem = paper_problem(omega_a=omega_a, inertia_est=inertia, w2=MIXED_W2, w3=MIXED_W3)
    bound, _ = problem.lower_bound()
    runs = [(f"youla-{form}", f"N={n} pole={omega_a:g}", lambda f=form, n=n: synthesize(
        problem, method="youla", basis_size=n, basis_pole=omega_a, formulation=f)) for n in (8, 16) for form in ("socp", "kyp")]
    runs += [("lmi", f"eps={eps:g}", lambda e=eps: synthesize(problem, method="lmi", epsilon=e)) for eps in (1e-1, 1e-2, 1e-3)]
    return _table_rows(runs, lambda r: {
        "gamma": r.gamma, "lower_bound": bound, "over_bound": r.gamma / bound - 1, "solver_gamma": r.solver_gamma,
        "gamma_reduced": r.certificate_reduced.gamma}, failed={"gamma": math.nan})


def _peer_row(reference, problem, runner, timeout: float) -> dict:
    """One peer on one problem: its status, its own gamma and the toolkit's certificate of its controller."""
    import control

    from hinfdesign.synthesis.result import certify

    peer = runner(reference.plant, reference.w1, reference.w2, reference.w3, timeout=timeout)
    row = {"status": peer.status, "seconds": peer.seconds, "gamma_reported": peer.gamma_reported}
    matrices = peer.matrices()
    if matrices is None:
        row["message"] = peer.message
        return row
    a, b, c, d = matrices
    controller = control.ss(a, b, c, d) if a.size else control.ss([], [], [], d)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cert = certify(problem, controller)
    row.update(gamma=cert.gamma, excess=cert.gamma / reference.reference_gamma - 1, stable=cert.closed_loop_stable)
    return row


def suite_rows(*, names=None, peers: bool = True, methods=SUITE_METHODS, peer_timeout: float = 30.0,
               family: str = "reference") -> list[dict]:
    """One row per suite problem of ``family``: reference, each method's and each peer's certified excess and time.

    ``family``: "reference" (the suite's problems), "flexible" (its flexible-structure family,
    :mod:`studies.bench.flexible_family`) or "all".
    """
    from hinfdesign.errors import JointDesignError
    from hinfdesign.synthesis.registry import synthesize

    from studies.bench import peers as peer_runners
    from studies.bench.synthesis_suite import suite_family, suite_problem

    runners = {"python-control": peer_runners.python_control_mixsyn}
    if peer_runners.octave_available():
        runners["octave"] = peer_runners.octave_mixsyn
    rows = []
    for reference in suite_family(family):
        if names is not None and reference.name not in names:
            continue
        problem = suite_problem(reference)
        row = {"problem": reference.name, "kind": reference.reference_kind, "reference": reference.reference_gamma}
        for method in methods:
            started = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    gamma = synthesize(problem, method=method).gamma
                    row[f"{method}_excess"] = gamma / reference.reference_gamma - 1
                except (JointDesignError, ArithmeticError, RuntimeError, ValueError) as exc:
                    row[f"{method}_excess"] = f"failed: {type(exc).__name__}"
            row[f"{method}_s"] = time.perf_counter() - started
        for name, runner in (runners.items() if peers else ()):
            peer = _peer_row(reference, problem, runner, peer_timeout)
            row[f"{name}_excess"] = peer.get("excess", peer["status"])
            row[f"{name}_s"] = peer["seconds"]
        rows.append(row)
    return rows


#: The child that times the default ``synthesize`` of another checkout: argv = [checkout, problem names...];
#: it prints one JSON line per problem the checkout's suite has (name, seconds, certified gamma or the failure).
_BASELINE_CHILD = """
import json, sys, time, warnings
sys.path.insert(0, sys.argv[1])
warnings.simplefilter("ignore")
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem
from hinfdesign.synthesis.registry import synthesize
wanted = set(sys.argv[2:])
for reference in REFERENCE_PROBLEMS:
    if reference.name not in wanted:
        continue
    problem = suite_problem(reference)
    started = time.perf_counter()
    try:
        gamma = synthesize(problem).gamma
    except Exception as exc:
        gamma = "failed: " + type(exc).__name__
    print(json.dumps({"problem": reference.name, "s": time.perf_counter() - started, "gamma": gamma}), flush=True)
"""


def baseline_rows(baseline, names, *, timeout: float = 3600.0) -> dict:
    """Default ``synthesize`` time and certified gamma of another checkout of this toolkit, per problem name.

    ``baseline`` is a folder holding that checkout's ``hinfdesign`` and ``studies`` (e.g. a git worktree of an
    earlier commit); it runs in a child interpreter with that folder first on its path, over the problems of
    ``names`` that its own suite defines. Nothing of the folder is evaluated here: its code runs in the child.
    """
    import json
    import subprocess
    import sys
    from pathlib import Path

    from hinfdesign.errors import InvalidArgumentError

    folder = Path(baseline)
    if not ((folder / "hinfdesign").is_dir() and (folder / "studies" / "bench" / "synthesis_suite.py").is_file()):
        raise InvalidArgumentError("baseline", str(baseline), "a checkout of this toolkit (a folder with hinfdesign/ "
                                                              "and studies/bench/synthesis_suite.py)")
    done = subprocess.run([sys.executable, "-c", _BASELINE_CHILD, str(folder.resolve()), *names],
                          capture_output=True, text=True, timeout=timeout, cwd=folder)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise InvalidArgumentError("baseline", str(baseline), f"a checkout whose suite runs ({last})")
    return {row["problem"]: row for row in map(json.loads, done.stdout.splitlines())}


def _suite_payload(family: str, baseline=None) -> dict:
    import statistics

    rows = suite_rows(family=family)
    medians = {f"median_{method}_s": statistics.median(row[f"{method}_s"] for row in rows) for method in SUITE_METHODS}
    compared = {}
    if baseline is not None:
        other = baseline_rows(baseline, [row["problem"] for row in rows])
        for row in rows:
            if row["problem"] in other:
                found = other[row["problem"]]
                row["baseline_auto_s"] = found["s"]
                row["baseline_auto_excess"] = found["gamma"] / row["reference"] - 1 \
                    if isinstance(found["gamma"], float) else found["gamma"]
        timed = [row for row in rows if "baseline_auto_s" in row]
        if timed:
            base = statistics.median(row["baseline_auto_s"] for row in timed)
            now = statistics.median(row["auto_s"] for row in timed)
            compared = {"baseline": str(baseline), "baseline_problems": len(timed), "median_baseline_auto_s": base,
                        "median_auto_over_baseline": now / base}
    return {"benchmark": "synth --suite", "family": family, "problems": len(rows), "results": rows,
            **medians, **compared, "median_auto_over_lmi": medians["median_auto_s"] / medians["median_lmi_s"],
            "note": "excess = certified gamma / reference - 1 (negative: below a peer reference); a peer's gamma "
                    "is the toolkit's certificate of the controller it returned; wall-clock seconds on a shared "
                    "machine (python-control's include its child interpreter's start-up)"}


def run(*, omega_a: float = 15.0, inertia_est: float = 0.71, repeats: int = 3, table: bool = False,
        suite: bool = False, family: str = "reference", baseline=None) -> dict:
    """Time the synthesis methods on the paper's problem side by side, or run the reference suite (module docstring).

    Parameters
    ----------
    omega_a : float
        The weight's corner (rad/s).
    inertia_est : float
        I_hat.
    repeats : int
        Interleaved repetitions.
    table : bool
        Add the convergence and mixed-sensitivity tables.
    suite : bool
        Run the reference suite (:mod:`studies.bench.synthesis_suite`) with the peers instead.
    family : {"reference", "flexible", "all"}
        With ``suite``: which of the suite's families
        (:func:`~studies.bench.synthesis_suite.suite_family`).
    baseline : path, optional
        With ``suite``: another checkout of the toolkit whose default ``synthesize`` is timed on the same
        problems in the same run (:func:`baseline_rows`), and the ratio of the medians reported.

    Returns
    -------
    dict
        JSON-ready rows: time, certified gamma and gamma/gamma* - 1 per method (per problem with ``suite``).
    """
    from hinfdesign.paper.weights import weight_at_infinity
    from hinfdesign.synthesis.problem import paper_problem

    if suite:
        return _suite_payload(family, baseline)
    if baseline is not None:
        from hinfdesign.errors import InvalidArgumentError

        raise InvalidArgumentError("baseline", str(baseline), "used with --suite (the suite is what it is timed on)")

    from studies.bench.timing import time_side_by_side

    problem = paper_problem(omega_a=omega_a, inertia_est=inertia_est)
    gamma_star = weight_at_infinity(omega_a)  # Eq. (21) with b = 3 omega_a
    methods = _methods(problem, omega_a, inertia_est)
    gammas = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, fn in methods.items():
            gammas[name] = fn()
        timings = time_side_by_side(methods, repeats=repeats)
    reference = timings["youla-socp N=16"].median_s
    rows = [{"method": name, "median_s": timings[name].median_s, "min_s": timings[name].min_s,
             "time_ratio_to_youla": timings[name].median_s / reference,
             "gamma": gammas[name], "gamma_over_gamma_star_minus_1": gammas[name] / gamma_star - 1}
            for name in methods]
    payload = {"benchmark": "synth", "omega_a": omega_a, "inertia_est": inertia_est,
               "gamma_star": gamma_star, "repeats": repeats, "results": rows,
               "note": "wall-clock medians on a shared machine; each call includes certification"}
    if table:
        payload["convergence_table"] = convergence_table(problem, gamma_star, omega_a)
        payload["mixed_sensitivity_table"] = mixed_table(omega_a, inertia_est)
    return payload
