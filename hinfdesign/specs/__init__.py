"""Specifications for the joint's task, checked on the simulator's linearisation.

- :mod:`~hinfdesign.specs.design_model`: the design model, 1/(I s^2) over an inertia interval with the
  force loop's lag, the sample hold and the velocity filter;
- :mod:`~hinfdesign.specs.interval_margin`: robust stability and the exact peaks of |S| and |T| over the
  whole interval;
- :mod:`~hinfdesign.specs.anchors`: the best PID of Eqs. (12)-(17) and lead of Eq. (22) under a margin bound,
  by worst RMS tracking error along a sampled reference.
"""

from hinfdesign._lazy import lazy_exports

_EXPORTS = {
    "DesignModel": "hinfdesign.specs.design_model",
    "RealisedController": "hinfdesign.specs.design_model",
    "DEFAULT_FORCE_BANDWIDTH_HZ": "hinfdesign.specs.design_model",
    "DEFAULT_RATE_HZ": "hinfdesign.specs.design_model",
    "DEFAULT_VELOCITY_FILTER_HZ": "hinfdesign.specs.design_model",
    "simulator_velocity_filter_hz": "hinfdesign.specs.design_model",
    "IntervalPeak": "hinfdesign.specs.interval_margin",
    "IntervalEnvelope": "hinfdesign.specs.interval_margin",
    "IntervalMargin": "hinfdesign.specs.interval_margin",
    "robust_stability": "hinfdesign.specs.interval_margin",
    "interval_envelope": "hinfdesign.specs.interval_margin",
    "interval_margin": "hinfdesign.specs.interval_margin",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
