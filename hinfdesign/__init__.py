"""Control design and analysis for the redundantly actuated joint (Boulet and Hayward, Section 4).

Modules, one idea each:

- :mod:`~hinfdesign.plant`, :mod:`~hinfdesign.weights`: G(s) = 1/(I s^2) (Eq. 11) and W(s) (Eq. 20);
- :mod:`~hinfdesign.analytic`: the closed-form optimal sensitivity and lead controller (Eqs. 21-22);
- :mod:`~hinfdesign.servo`: the robust-servomechanism PID (Eqs. 12-17) and the baseline PD;
- :mod:`~hinfdesign.controllers`: the three as one :class:`JointController` type;
- :mod:`~hinfdesign.analysis`: exact margins and stable inertia-ratio intervals;
- :mod:`~hinfdesign.norms`: the independent H-infinity norm certifier;
- :mod:`~hinfdesign.mixed_sensitivity`, :mod:`~hinfdesign.tf_expression`: synthesis problems and weights
  written as expressions in s;
- :mod:`~hinfdesign.youla` (with ``youla_socp``, ``youla_kyp``, ``coprime``, ``laguerre``),
  :mod:`~hinfdesign.lmi_synthesis` (with ``lmi_sgc``), :mod:`~hinfdesign.riccati`
  (with ``hinf_assumptions``): numerical synthesis, each certified by
  :mod:`~hinfdesign.synthesis_result` and reduced by :mod:`~hinfdesign.reduction`;
- :mod:`~hinfdesign.robustness` (with ``inertia_range``, ``sensitivity_envelope``),
  :mod:`~hinfdesign.robust_youla` (with ``robust_youla_refine``), :mod:`~hinfdesign.structured`:
  analysis and design over a range of inertias;
- :mod:`~hinfdesign.errors`, :mod:`~hinfdesign.validation`, :mod:`~hinfdesign.clarabel`: the shared
  exception hierarchy, checks and convex-solver call.
"""

from .analysis import LoopAnalysis, analyze_loop, loop_response, stable_gain_intervals, stable_inertia_ratios
from .analytic import AnalyticDesign, analytic_hinf_design, lead_controller, optimal_sensitivity
from .controllers import CONTROLLER_NAMES, JointController, paper_controller
from .errors import InfeasibleDesignError, InvalidArgumentError, JointDesignError, SolverError
from .norms import NormCertificate, hinf_norm
from .plant import PAPER_INERTIA_ESTIMATE, joint_plant
from .servo import DEFAULT_PD_POLES, DEFAULT_PID_POLES, PDDesign, ServoPIDDesign, pd_design, servo_pid_design
from .weights import PAPER_B_RATIO, PAPER_OMEGA_A, sensitivity_weight
from .mixed_sensitivity import MixedSensitivityProblem, mixed_sensitivity_problem, paper_problem
from .synthesis_result import SynthesisResult, certify
from .youla import youla_synthesis
from .lmi_synthesis import lmi_synthesis
from .riccati import riccati_synthesis
from .robustness import InertiaRange, robustness_analysis, worst_case_weighted_sensitivity
from .robust_youla import robust_youla_design
from .structured import structured_design

__all__ = [
    "joint_plant", "PAPER_INERTIA_ESTIMATE",
    "sensitivity_weight", "PAPER_OMEGA_A", "PAPER_B_RATIO",
    "AnalyticDesign", "analytic_hinf_design", "lead_controller", "optimal_sensitivity",
    "PDDesign", "ServoPIDDesign", "pd_design", "servo_pid_design", "DEFAULT_PID_POLES", "DEFAULT_PD_POLES",
    "JointController", "paper_controller", "CONTROLLER_NAMES",
    "LoopAnalysis", "analyze_loop", "loop_response", "stable_gain_intervals", "stable_inertia_ratios",
    "NormCertificate", "hinf_norm",
    "MixedSensitivityProblem", "mixed_sensitivity_problem", "paper_problem",
    "SynthesisResult", "certify", "youla_synthesis", "lmi_synthesis", "riccati_synthesis",
    "InertiaRange", "robustness_analysis", "worst_case_weighted_sensitivity", "robust_youla_design",
    "structured_design",
    "JointDesignError", "InvalidArgumentError", "InfeasibleDesignError", "SolverError",
]
