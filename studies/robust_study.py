"""A controller designed for a range of inertias, beside the paper's baselines (``jointdesign robust``).

The study (:func:`robust_study`) designs for I in [I_min, I_max] by the convex
Youla method (:mod:`hinfdesign.robust.robust_youla`) or by fixed-structure tuning
(:mod:`hinfdesign.robust.structured`), then reports for the design and for the
paper's lead (Eq. 22) and servo PID (Eqs. 12-17), both designed for the
geometric-mean inertia sqrt(I_min I_max): the nominal ||W S||_inf at the
controller's own I_hat, the exact worst case over the range with the inertia
where it occurs (:mod:`hinfdesign.robust.robustness`), the exact set of stable
inertia ratios, and, unless ``--no-simulate``, the RMS tracking error of the
simulated joint (:mod:`studies.sweeps.nonlinear`, experiment-like trajectory)
at a few inertias across the range. :func:`save_robust_design` keeps the design as a design file
(:func:`studies.design_file.save_controller`), certified on the paper's problem at its own I_hat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


__all__ = ["RobustStudy", "robust_study", "save_robust_design", "controller_record", "METHODS",
           "MAX_SIMULATE_POINTS"]

METHODS = ("youla", "structured")
#: Most inertias simulated across the range: the worst RMS error over a 1-D range is found with far fewer,
#: and each one adds a simulated joint to the batch of every controller.
MAX_SIMULATE_POINTS = 1000


@dataclass(frozen=True)
class RobustStudy:
    """The design and the two baselines, each as a plain record (see :func:`controller_record`)."""

    method: str
    structure: str | None
    inertia_range: tuple[float, float]
    design: dict
    baselines: dict
    details: dict = field(default_factory=dict)
    #: The controller objects by label ("design", "lead", "pid"), for plots; not part of the JSON.
    controllers: dict = field(default_factory=dict, compare=False, repr=False)
    #: The design file the design was saved to (:func:`save_robust_design`), if any.
    saved: str | None = None

    def to_dict(self) -> dict:
        """The study as a JSON-ready dict.

        Returns
        -------
        dict
        """
        out = {"method": self.method, "structure": self.structure, "inertia_range": list(self.inertia_range)}
        out.update(self.design)
        out["baselines"] = self.baselines
        out["design_details"] = self.details
        if self.saved is not None:
            out["saved"] = self.saved
        return out

    def __str__(self) -> str:
        lines = [f"robust design ({self.method}{'/' + self.structure if self.structure else ''}) for I in "
                 f"[{self.inertia_range[0]:g}, {self.inertia_range[1]:g}], against the paper's lead and PID "
                 f"designed for the geometric mean:"]
        header = ("controller", "order", "I_hat", "nominal gamma", "worst-case gamma", "at I", "stable I/I_hat",
                  "worst RMS (mrad)")
        rows = [header]
        for name, record in (("design", self.design["controller"]), *self.baselines.items()):
            tracking = record.get("tracking") or {}
            worst = tracking.get("worst_rms_error_rad")
            ratios = " u ".join(f"({lo:.4g}, {hi:.4g})" for lo, hi in record["stable_inertia_ratios"])
            rows.append((name, "-" if record.get("order") is None else str(record["order"]),
                         f"{record['inertia_est']:.4g}", f"{record['gamma_nominal']:.6g}",
                         f"{record['worst_case_gamma']:.6g}", f"{record['worst_case_inertia']:.4g}", ratios,
                         "-" if worst is None else f"{1e3 * worst:.4g}"))
        widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
        lines += ["  " + "  ".join(c.ljust(w) if i in (0, 6) else c.rjust(w) for i, (c, w) in
                                   enumerate(zip(row, widths))) for row in rows]
        if self.saved is not None:
            lines.append(f"saved to {self.saved}")
        return "\n".join(lines)


def controller_record(controller, inertia_range, *, weight=None, simulate_points: int = 0) -> dict:
    """Figures of one controller over the range: coefficients, realisation, nominal and worst-case gamma.

    Parameters
    ----------
    controller : JointController
        The controller.
    inertia_range : InertiaRange or (float, float)
        [I_min, I_max].
    weight : control.TransferFunction, optional
        W(s); default Eq. (20).
    simulate_points : int, optional
        Number of inertias in the range at which the nonlinear simulation is run (0: none).

    Returns
    -------
    dict
        JSON-ready figures (:func:`hinfdesign.robust.robustness.robustness_analysis` and the realisation).
    """
    import control

    from hinfdesign.numerics.polynomials import tf_coefficients
    from hinfdesign.robust.robustness import robustness_analysis

    analysis = robustness_analysis(controller, inertia_range, weight=weight)
    feedback = controller.feedback
    num, den = tf_coefficients(feedback)
    record = {"name": controller.name, "inertia_est": controller.inertia_est, "num": num, "den": den}
    if num.size <= den.size:
        ss = feedback if isinstance(feedback, control.StateSpace) else control.ss(feedback)
        record.update({"A": np.asarray(ss.A), "B": np.asarray(ss.B), "C": np.asarray(ss.C), "D": np.asarray(ss.D),
                       "order": int(ss.nstates)})
    else:  # the paper's ideal PID has no state-space realisation
        record.update({"A": None, "B": None, "C": None, "D": None, "order": None,
                       "note": "improper (ideal PID): no state-space realisation"})
    worst = analysis.worst_case
    record.update({"gamma_nominal": analysis.gamma_nominal, "worst_case_gamma": worst.value,
                   "worst_case_inertia": worst.inertia, "worst_case_frequency_rad_s": worst.frequency,
                   "worst_case_piece": worst.piece, "robustly_stable": analysis.robustly_stable,
                   "stable_inertia_ratios": [list(iv) for iv in analysis.stable_inertia_ratios],
                   "stable_inertia_intervals": [list(iv) for iv in analysis.stable_inertia_intervals]})
    if simulate_points:
        record["tracking"] = _tracking(controller, inertia_range, simulate_points)
    return record


def _tracking(controller, inertia_range, points: int) -> dict:
    from hinfdesign.robust.robustness import InertiaRange

    from studies.sweeps.nonlinear import simulated_sweep
    from studies.simulation.trajectories import experiment_trajectory

    rng = InertiaRange.of(inertia_range)
    inertias = np.geomspace(rng.minimum, rng.maximum, points) if points > 1 else np.array([rng.geometric_mean])
    trajectory = experiment_trajectory()
    sweep = simulated_sweep(controller, inertias / controller.inertia_est, trajectory,
                            duration=trajectory.default_duration)
    rms = sweep.metrics.rms_error_rad
    stable = sweep.metrics.stable
    return {"trajectory": str(trajectory), "inertias": inertias, "rms_error_rad": rms,
            "max_error_rad": sweep.metrics.max_error_rad, "verdict": [str(v) for v in sweep.metrics.verdict],
            "worst_rms_error_rad": float(np.max(rms)) if np.all(stable) else math.inf}


def _require_simulation_fits(points) -> None:
    """Refuse ``simulate_points`` beyond MAX_SIMULATE_POINTS or this machine's time, before any design."""
    from hinfdesign.errors import InvalidArgumentError
    from studies.resources import require_resources, simulation_seconds
    from studies.simulation.trajectories import experiment_trajectory

    if isinstance(points, bool) or not isinstance(points, int) or not 0 <= points <= MAX_SIMULATE_POINTS:
        raise InvalidArgumentError("simulate_points", points, f"an integer in [0, {MAX_SIMULATE_POINTS}]")
    steps = experiment_trajectory().default_duration * 1000.0
    require_resources("simulate_points", points, what=f"3 controllers on {points} inertias",
                      seconds=3 * simulation_seconds(steps, points))


def robust_study(inertia_range, *, method: str = "youla", structure: str = "lead", omega_a: float = 15.0,
                 max_control_sensitivity: float | None = None, starts: int = 4, basis_size: int = 16,
                 simulate_points: int = 5, progress: bool | None = False) -> RobustStudy:
    """Design for the range by ``method`` and compare with the paper's lead and PID (module docstring).

    Parameters
    ----------
    inertia_range : InertiaRange or (float, float)
        [I_min, I_max].
    method : {"youla", "structured"}
        :func:`hinfdesign.robust.robust_youla.robust_youla_design` or
        :func:`hinfdesign.robust.structured.structured_design`.
    structure : {"lead", "pid"}
        The structure of a structured design.
    omega_a : float
        The weight's corner (rad/s).
    max_control_sensitivity : float, optional
        The gain budget c_max; default the paper's lead designed for I_max.
    starts : int
        Starts of the structured search.
    basis_size : int
        Laguerre basis size of the Youla design.
    simulate_points : int
        Inertias at which each controller is simulated.

    progress : bool or None
        A bar on stderr over the four steps (design, its record, two baselines); None: on a terminal.
    Returns
    -------
    RobustStudy
    """
    from studies.montecarlo.executors import progress_bar, ticking
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.robust.robust_youla import robust_youla_design
    from hinfdesign.robust.robustness import InertiaRange
    from hinfdesign.robust.structured import structured_design
    from hinfdesign.validation import require_choice
    from hinfdesign.paper.weights import sensitivity_weight

    rng = InertiaRange.of(inertia_range)
    method = require_choice("method", method, METHODS)
    _require_simulation_fits(simulate_points)
    weight = sensitivity_weight(omega_a)
    bar = progress_bar(4, description=f"robust {method}: design", enabled=progress)
    with ticking(bar):
        if method == "youla":
            result = robust_youla_design(rng, omega_a=omega_a, max_control_sensitivity=max_control_sensitivity,
                                         basis_size=basis_size)
            details = {k: v for k, v in result.to_dict().items() if k != "worst_case"}
            structure = None
        else:
            result = structured_design(rng, structure=structure, omega_a=omega_a, starts=starts,
                                       max_control_sensitivity=max_control_sensitivity)
            details = {k: v for k, v in result.to_dict().items() if k != "worst_case"}
        bar.update(1)
        bar.set_description(f"robust {method}: analysis")
        design = {"controller": controller_record(result.controller, rng, weight=weight,
                                                  simulate_points=simulate_points)}
        design.update({k: design["controller"][k] for k in ("gamma_nominal", "worst_case_gamma", "worst_case_inertia",
                                                             "stable_inertia_ratios", "robustly_stable")})
        bar.update(1)
        bar.set_description(f"robust {method}: baselines")
        i_hat = rng.geometric_mean
        baselines = {}
        controllers = {"design": result.controller}
        for name, label in (("hinf", "lead"), ("pid", "pid")):
            baseline = paper_controller(name, inertia_est=i_hat, omega_a=omega_a)
            controllers[label] = baseline
            record = controller_record(baseline, rng, weight=weight, simulate_points=simulate_points)
            record["designed_for"] = f"I_hat = sqrt({rng.minimum:g} * {rng.maximum:g}) = {i_hat:.6g}"
            baselines[label] = record
            bar.update(1)
    bar.close()
    return RobustStudy(method=method, structure=structure, inertia_range=(rng.minimum, rng.maximum),
                       design=design, baselines=baselines, details=details, controllers=controllers)


def save_robust_design(study: RobustStudy, path, *, omega_a: float = 15.0) -> RobustStudy:
    """Write the study's design as a design file; return the study with ``saved`` set.

    The file's problem is the paper's (Eq. 19-20 with W of Eq. 20 at ``omega_a``) at the
    design's own I_hat, the nominal problem whose gamma the study reports; the range and the
    worst case over it are kept in its ``options``.
    """
    import dataclasses

    from hinfdesign.synthesis.problem import paper_problem
    from studies.design_file import save_controller

    controller = study.controllers["design"]
    problem = paper_problem(omega_a=omega_a, inertia_est=controller.inertia_est)
    options = {"inertia_range": list(study.inertia_range), "structure": study.structure,
               "worst_case_gamma": study.design["worst_case_gamma"],
               "worst_case_inertia": study.design["worst_case_inertia"]}
    written = save_controller(path, problem, controller.feedback, method=f"robust-{study.method}", options=options)
    return dataclasses.replace(study, saved=str(written))
