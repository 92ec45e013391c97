"""The nonlinear joint in simulation: batched joint dynamics with hydraulic force loops, sensors and friction,
discretised controllers, allocators in the loop, reference trajectories and the Section 5 scenarios; any SISO
plant in a sampled loop with its step metrics."""

from hinfdesign._lazy import lazy_exports

_EXPORTS = {
    "JointParameters": "studies.simulation.joint",
    "simulate": "studies.simulation.joint",
    "experiment_trajectory": "studies.simulation.trajectories",
    "make_trajectory": "studies.simulation.trajectories",
    "get_scenario": "studies.simulation.scenarios",
    "sampled_loop": "studies.simulation.plant_loop",
    "simulate_plant": "studies.simulation.plant_loop",
    "loop_step_metrics": "studies.simulation.step_metrics",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
