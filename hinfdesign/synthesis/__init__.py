"""Numerical H-infinity synthesis of the weighted-sensitivity problem, certified on the exact problem.

- :mod:`~hinfdesign.synthesis.problem`, :mod:`~hinfdesign.synthesis.tf_expression`: problems, weights as expressions in s;
- :mod:`~hinfdesign.synthesis.youla`, :mod:`~hinfdesign.synthesis.lmi`, :mod:`~hinfdesign.synthesis.riccati`:
  the methods (with :mod:`~hinfdesign.synthesis.assumptions` for the Riccati standard assumptions);
- :mod:`~hinfdesign.synthesis.bounds`: interpolation (Nevanlinna-Pick) lower bounds, exact for one-block problems;
- :mod:`~hinfdesign.synthesis.result`: certification of a returned controller and its reduction;
- :mod:`~hinfdesign.synthesis.registry`: :func:`synthesize`, the one dispatch on a method name.
"""

from hinfdesign._lazy import lazy_exports

_EXPORTS = {
    "MixedSensitivityProblem": "hinfdesign.synthesis.problem",
    "PaperParameters": "hinfdesign.synthesis.problem",
    "mixed_sensitivity_problem": "hinfdesign.synthesis.problem",
    "paper_problem": "hinfdesign.synthesis.problem",
    "LowerBound": "hinfdesign.synthesis.bounds",
    "lower_bound": "hinfdesign.synthesis.bounds",
    "SynthesisResult": "hinfdesign.synthesis.result",
    "certify": "hinfdesign.synthesis.result",
    "synthesize": "hinfdesign.synthesis.registry",
    "METHODS": "hinfdesign.synthesis.registry",
    "parse_tf": "hinfdesign.synthesis.tf_expression",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
