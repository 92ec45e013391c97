"""Simulation and sweep speed: vectorised loops beside solve_ivp and python-control references.

Three cases, each timed side by side in one run (medians, :mod:`studies.bench.timing`):

1. ``single``: one 10 s simulation at 1 kHz (hydraulic actuators, experiment-like
   motion) versus scipy ``solve_ivp`` on the same loop in continuous time
   (:mod:`studies.simulation.reference_loop`); target under 0.5 s.
2. ``batch``: ``--batch`` (1000) such simulations with inertia ratios 0.1..5 in one
   vectorised loop, versus solve_ivp run by run on ``--reference-runs`` of them,
   extrapolated per run; target under 20 s.
3. ``sweep``: the linear sweep of 10^4 ratios x 10^3 frequencies (margins, peak
   |S|, bandwidth, step metrics) versus python-control per ratio
   (``stability_margins``, ``frequency_response``, ``step_info``) on
   ``--reference-ratios`` of them, extrapolated; target under 1 s.

Extrapolated references are marked as such (``items_per_call`` < the workload).
"""

from __future__ import annotations

from hinfdesign.errors import InvalidArgumentError

__all__ = ["run", "TARGETS_S", "CASES"]

#: Time budgets on one core, seconds: one simulation, a batch of simulations, a linear sweep.
TARGETS_S = {"single": 0.5, "batch": 20.0, "sweep": 1.0}
CASES = tuple(TARGETS_S)




def run(*, repeats: int = 3, batch: int = 1000, reference_runs: int = 3, ratios: int = 10_000, reference_ratios: int = 20, cases: str = "single,batch,sweep") -> dict:
    """Time the simulator and the linear sweep beside their references (module docstring).

    Parameters
    ----------
    repeats : int
        Interleaved repetitions.
    batch : int
        Simulations in the batch case.
    reference_runs : int
        solve_ivp runs for the batch reference (extrapolated).
    ratios : int
        Inertia ratios of the sweep case.
    reference_ratios : int
        python-control runs for the sweep reference (extrapolated).
    cases : str
        Comma-separated subset of ``single,batch,sweep``.

    Returns
    -------
    dict
        JSON-ready timings with :data:`TARGETS_S`.
    """
    import numpy as np

    from hinfdesign.paper.controllers import paper_controller

    from studies.sweeps.linear import default_frequencies, linear_sweep
    from studies.simulation.reference_loop import reference_simulation
    from studies.simulation.joint import JointParameters, simulate
    from studies.bench.timing import time_side_by_side
    from studies.simulation.trajectories import experiment_trajectory

    cases = [c.strip() for c in str(cases).split(",") if c.strip()]
    if not cases or any(c not in CASES for c in cases):
        raise InvalidArgumentError("cases", ",".join(cases), "a comma-separated subset of " + ", ".join(CASES))
    pid = paper_controller("pid")
    traj = experiment_trajectory()
    payload: dict = {"targets_s": TARGETS_S, "cases": {}}

    def report(name, timings, workload, ours="vectorised"):
        ref = [k for k in timings if k != ours][0]
        per_run_ref = timings[ref].per_item_s * workload
        payload["cases"][name] = {
            "timings": {k: t.to_dict() for k, t in timings.items()},
            "ours_s": timings[ours].median_s, "reference_s_for_workload": per_run_ref,
            "reference_extrapolated": timings[ref].items_per_call < workload,
            "speedup": per_run_ref / timings[ours].median_s,
            "target_s": TARGETS_S[name], "meets_target": timings[ours].median_s < TARGETS_S[name]}

    if "single" in cases:
        one = JointParameters.batch(inertia=1.42)
        ours = simulate(pid, one, traj, duration=10.0, record=True)
        g_ref = reference_simulation(pid, 1.42, traj, duration=10.0).angle
        timings = time_side_by_side({
            "vectorised": lambda: simulate(pid, one, traj, duration=10.0, record=True),
            "solve_ivp": lambda: reference_simulation(pid, 1.42, traj, duration=10.0)}, repeats=repeats)
        report("single", timings, 1)
        payload["cases"]["single"]["max_angle_difference_rad"] = float(np.max(np.abs(ours.angle[0] - g_ref)))
    if "batch" in cases:
        batch_ratios = np.logspace(-1, np.log10(5.0), batch)
        params = JointParameters.batch(inertia=0.71 * batch_ratios)
        picks = np.linspace(0, batch - 1, reference_runs).astype(int)

        def references():
            for i in picks:
                reference_simulation(pid, 0.71 * batch_ratios[i], traj, duration=10.0)

        timings = time_side_by_side({
            "vectorised": lambda: simulate(pid, params, traj, duration=10.0, record=False),
            "solve_ivp": references}, repeats=1, items_per_call={"vectorised": batch,
                                                                "solve_ivp": reference_runs})
        report("batch", timings, batch)
    if "sweep" in cases:
        import control

        sweep_ratios = np.logspace(-2, 2, ratios)
        omega = default_frequencies(1000)
        picks = sweep_ratios[np.linspace(0, ratios - 1, reference_ratios).astype(int)]
        picks = picks[picks < 7.8]  # step_info needs a stable loop

        def python_control():
            for rho in picks:
                loop = pid.feedback * control.tf([1.0], [0.71 * rho, 0.0, 0.0])
                control.stability_margins(loop)
                sens = control.feedback(1, loop)
                np.max(np.abs(control.frequency_response(sens, omega).magnitude))
                control.step_info(control.feedback(loop, 1))

        timings = time_side_by_side({
            "vectorised": lambda: linear_sweep(pid, sweep_ratios, omega=omega),
            "python-control": python_control}, repeats=repeats,
            items_per_call={"vectorised": ratios, "python-control": len(picks)})
        report("sweep", timings, ratios)
    return payload
