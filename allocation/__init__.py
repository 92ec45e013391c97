"""Actuator force allocation for the redundantly actuated joint (Boulet and Hayward, Sec. 3)."""

from .problem import NORMS, AllocationProblem, AllocationResult, Preload, build_problem
from .closed_forms import (blended_forces, min_inf_norm_forces, min_one_norm_forces, min_two_norm_forces,
                           nullspace_direction, preload_direction, two_norm_with_preload,
                           weighted_two_norm_forces)
from .allocate import METHODS, allocate
from .kinematics import ACTUATOR_FORCE_LIMIT_N, DEFAULT_GEOMETRY, JointGeometry

__all__ = [
    "allocate", "METHODS", "NORMS", "Preload", "AllocationResult", "AllocationProblem", "build_problem",
    "JointGeometry", "DEFAULT_GEOMETRY", "ACTUATOR_FORCE_LIMIT_N",
    "min_two_norm_forces", "weighted_two_norm_forces", "min_inf_norm_forces", "min_one_norm_forces",
    "preload_direction", "nullspace_direction", "two_norm_with_preload", "blended_forces",
]
