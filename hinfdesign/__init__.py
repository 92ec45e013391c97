"""Control design and analysis for the redundantly actuated joint (Boulet and Hayward, Section 4).

Wings (sub-packages), imports running downwards only:

- :mod:`hinfdesign.errors`, :mod:`hinfdesign.validation`: the ground floor (exception hierarchy, argument checks);
- :mod:`hinfdesign.numerics`: polynomials and the frequency scale, coprime factors, Laguerre bases, the
  independent H-infinity norm certifier, model reduction;
- :mod:`hinfdesign.paper`: the paper's plant and weight (Eqs. 11, 20), the closed-form design (Eqs. 21-22),
  the servo PID (Eqs. 12-17) and the three as one controller type;
- :mod:`hinfdesign.analysis`: exact margins and stable inertia-ratio intervals;
- :mod:`hinfdesign.synthesis`: mixed-sensitivity problems, Youla / LMI / Riccati synthesis, certification,
  and :func:`synthesize`, the one dispatch on a method name;
- :mod:`hinfdesign.robust`: analysis and design over a range of inertias;
- :mod:`hinfdesign.specs`: the task's design model (force lag, hold, velocity filter over an inertia
  interval), its exact margin over the interval, tracking along a reference, and the tuned PID and lead anchors;
- ``hinfdesign._convex``: one Clarabel call for every convex program; :mod:`hinfdesign.solver_status`: the one
  table that judges every solver status (Clarabel, cvxpy, DAQP).

Public names are exported lazily: ``import hinfdesign`` is cheap, and each name loads its module on first use.
"""

from hinfdesign._lazy import lazy_exports
from hinfdesign import _version

__version__ = _version.__version__

_EXPORTS = {
    "LoopAnalysis": "hinfdesign.analysis",
    "analyze_loop": "hinfdesign.analysis",
    "loop_response": "hinfdesign.analysis",
    "stable_gain_intervals": "hinfdesign.analysis",
    "stable_inertia_ratios": "hinfdesign.analysis",
    "AnalyticDesign": "hinfdesign.paper.analytic",
    "analytic_hinf_design": "hinfdesign.paper.analytic",
    "lead_controller": "hinfdesign.paper.analytic",
    "optimal_sensitivity": "hinfdesign.paper.analytic",
    "CONTROLLER_NAMES": "hinfdesign.paper.controllers",
    "JointController": "hinfdesign.paper.controllers",
    "paper_controller": "hinfdesign.paper.controllers",
    "InfeasibleDesignError": "hinfdesign.errors",
    "InvalidArgumentError": "hinfdesign.errors",
    "JointDesignError": "hinfdesign.errors",
    "SolverError": "hinfdesign.errors",
    "NormCertificate": "hinfdesign.numerics.norms",
    "hinf_norm": "hinfdesign.numerics.norms",
    "PAPER_INERTIA_ESTIMATE": "hinfdesign.paper.plant",
    "joint_plant": "hinfdesign.paper.plant",
    "DEFAULT_PD_POLES": "hinfdesign.paper.servo",
    "DEFAULT_PID_POLES": "hinfdesign.paper.servo",
    "PDDesign": "hinfdesign.paper.servo",
    "ServoPIDDesign": "hinfdesign.paper.servo",
    "pd_design": "hinfdesign.paper.servo",
    "servo_pid_design": "hinfdesign.paper.servo",
    "PAPER_B_RATIO": "hinfdesign.paper.weights",
    "PAPER_OMEGA_A": "hinfdesign.paper.weights",
    "sensitivity_weight": "hinfdesign.paper.weights",
    "MixedSensitivityProblem": "hinfdesign.synthesis.problem",
    "mixed_sensitivity_problem": "hinfdesign.synthesis.problem",
    "paper_problem": "hinfdesign.synthesis.problem",
    "SynthesisResult": "hinfdesign.synthesis.result",
    "certify": "hinfdesign.synthesis.result",
    "synthesize": "hinfdesign.synthesis.registry",
    "youla_synthesis": "hinfdesign.synthesis.youla.design",
    "lmi_synthesis": "hinfdesign.synthesis.lmi.design",
    "riccati_synthesis": "hinfdesign.synthesis.riccati",
    "InertiaRange": "hinfdesign.robust.inertia_range",
    "robustness_analysis": "hinfdesign.robust.robustness",
    "worst_case_weighted_sensitivity": "hinfdesign.robust.robustness",
    "robust_youla_design": "hinfdesign.robust.robust_youla",
    "structured_design": "hinfdesign.robust.structured",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
