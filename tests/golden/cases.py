"""CLI invocations whose ``--json`` output is kept in ``tests/golden/<name>.json``.

Each output was recorded from the command line; ``test_golden_outputs`` re-runs
the command and compares every key and value (numbers to 1e-9 relative), so a
change of any CLI JSON key or number shows up. Wall-clock timings and the
one-line ``summary`` text are not compared. After a deliberate change, rewrite
the files with ``python -m tests.golden.regenerate`` and say why in the commit.
"""

CASES = {
    "design_hinf": "design --controller hinf",
    "design_pid": "design --controller pid --inertia 0.2",
    "design_pd": "design --controller pd --inertia-est 0.5",
    "allocate_two": "allocate --angle 0.3 --torque 20",
    "allocate_inf_limits": "allocate --angle 0.3 --torque 40 --method inf-norm --fmin -510 --fmax 510",
    "allocate_qp_preload": "allocate --angle -0.2 --torque 30 --method qp --fmin -510 --fmax 510 --preload 50",
    "allocate_lp": "allocate --angle 1.0 --torque 10 --method lp --fmin -510 --fmax 510",
    "allocate_one": "allocate --angle 0.5 --torque 15 --method one-norm",
    "allocate_blend": "allocate --angle 0.5 --torque 15 --blend 0.3",
    "synth_analytic": "synth --method analytic",
    "synth_youla": "synth --method youla --basis 8",
    "synth_kyp": "synth --method youla --formulation kyp --basis 6",
    "synth_lmi": "synth --method lmi",
    "synth_riccati": "synth --method riccati",
    "synth_mixed": "synth --method youla --basis 8 --w2 0.01*s/(s/1000+1)",
    "robust_youla": "robust --inertia-range 0.2:1.5 --basis-size 6 --simulate-points 2",
    "robust_structured": "robust --inertia-range 0.2:1.5 --method structured --structure lead --starts 2 "
                         "--simulate-points 2",
    "simulate_pid": "simulate --controller pid --scenario overestimated",
    "simulate_sine": "simulate --controller hinf --trajectory sine --amplitude 0.2 --frequency 0.5 --actuator ideal "
                     "--duration 2",
    "sweep": "sweep --controllers hinf,pid,pd --points 50 --frequencies 50",
    "sweep_sim": "sweep --controllers hinf,pid --points 20 --frequencies 20 --simulate --sim-points 3 --duration 1",
    "montecarlo": "montecarlo --samples 6 --no-progress --duration 1",
    "compare": "compare --controllers hinf,pid",
}

#: Keys whose values depend on the machine's speed, or are prose, or (certified_by_reconstruction) are keyed by
#: numbers a solver produced; not compared.
IGNORED_KEYS = frozenset({"seconds", "solve_seconds", "total_seconds", "summary", "certified_by_reconstruction"})
