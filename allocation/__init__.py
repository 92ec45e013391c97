"""Actuator force allocation for the redundantly actuated joint (Boulet and Hayward, Sec. 3).

- :mod:`~allocation.kinematics`: the joint's geometry, lengths and Jacobian (Eqs. 1-7);
- :mod:`~allocation.closed_forms`: the 2-norm, infinity-norm, 1-norm and preload solutions (Eqs. 8-10);
- :mod:`~allocation.problem`: the lexicographic problem with limits, preload and rates, and its result;
- :mod:`~allocation.ladder`: :func:`allocate`, one entry over the solver ladder in :mod:`allocation.solvers`
  (vectorised nullspace, DAQP, and the Clarabel reference);
- :mod:`~allocation.blend`: the Sec. 3.3 blend of the 2-norm and infinity-norm forces.

Public names are exported lazily: ``import allocation`` loads neither python-control nor cvxpy.
"""

from hinfdesign._lazy import lazy_exports
from hinfdesign import _version

__version__ = _version.__version__

_EXPORTS = {
    "NORMS": "allocation.problem",
    "AllocationProblem": "allocation.problem",
    "AllocationResult": "allocation.problem",
    "Preload": "allocation.problem",
    "build_problem": "allocation.problem",
    "blended_forces": "allocation.closed_forms",
    "min_inf_norm_forces": "allocation.closed_forms",
    "min_one_norm_forces": "allocation.closed_forms",
    "min_two_norm_forces": "allocation.closed_forms",
    "nullspace_direction": "allocation.closed_forms",
    "preload_direction": "allocation.closed_forms",
    "two_norm_with_preload": "allocation.closed_forms",
    "weighted_two_norm_forces": "allocation.closed_forms",
    "METHODS": "allocation.ladder",
    "allocate": "allocation.ladder",
    "blended_allocation": "allocation.blend",
    "ACTUATOR_FORCE_LIMIT_N": "allocation.kinematics",
    "DEFAULT_GEOMETRY": "allocation.kinematics",
    "JointGeometry": "allocation.kinematics",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
