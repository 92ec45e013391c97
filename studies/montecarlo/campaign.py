"""Monte Carlo over the joint's uncertain parameters: distributions of the tracking metrics.

Uncertain parameters (:class:`Uncertainty`): the true inertia (I / I_hat
log-uniform in a range), the actuators' bandwidth (a uniform factor around 1),
Coulomb and viscous friction and the length-sensor noise (uniform from 0 to a
maximum). Every controller sees the same draws (common random numbers), so the
comparison between controllers is paired.

Determinism: the parameters come from ``SeedSequence(seed)``'s first child and
the sensor noise of chunk ``i`` from its ``i``-th spawned grandchild; chunks
have a fixed size, so the results depend on ``seed`` and ``chunk_size`` only,
never on the executor or the number of workers.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from hinfdesign.validation import require_count, require_in_range, require_positive

from studies.resources import require_resources, simulation_seconds

__all__ = ["Uncertainty", "MonteCarloResult", "monte_carlo", "summarise", "require_campaign_fits"]

_QUANTILES = (0.05, 0.5, 0.95)
# Bytes per sample of the drawn parameters, and of each controller's metrics.
_SAMPLE_BYTES = 100


@dataclass(frozen=True)
class Uncertainty:
    """Ranges of the uncertain parameters (module docstring)."""

    ratio_min: float = 0.5
    ratio_max: float = 2.0
    bandwidth_spread: float = 0.2
    coulomb_max: float = 1.0
    viscous_max: float = 0.5
    noise_max: float = 1e-5

    def __post_init__(self):
        require_positive("ratio_min", self.ratio_min)
        require_in_range("ratio_max", self.ratio_max, self.ratio_min, math.inf)
        require_in_range("bandwidth_spread", self.bandwidth_spread, 0.0, 1.0, high_open=True)
        for name in ("coulomb_max", "viscous_max", "noise_max"):
            require_in_range(name, getattr(self, name), 0.0, math.inf)

    def draw(self, rng: np.random.Generator, samples: int, inertia_est: float) -> dict:
        """Parameter arrays for ``samples`` joints (keywords of :meth:`JointParameters.batch`).

        Inertia log-uniform in [ratio_min, ratio_max] I_hat; bandwidth scale, friction and noise uniform.

        Parameters
        ----------
        rng : numpy.random.Generator
            The random source.
        samples : int
            Number of joints.
        inertia_est : float
            I_hat.

        Returns
        -------
        dict
        """
        log_ratio = rng.uniform(math.log(self.ratio_min), math.log(self.ratio_max), samples)
        return {"inertia": inertia_est * np.exp(log_ratio),
                "bandwidth_scale": rng.uniform(1 - self.bandwidth_spread, 1 + self.bandwidth_spread, samples),
                "coulomb_friction": rng.uniform(0, self.coulomb_max, samples),
                "viscous_friction": rng.uniform(0, self.viscous_max, samples),
                "length_noise": rng.uniform(0, self.noise_max, samples)}


def _run_chunk(task: dict) -> dict:
    """Simulate one chunk (module-level so that process and Dask workers can unpickle it)."""
    from hinfdesign.paper.controllers import paper_controller

    from studies.simulation.joint import JointParameters, simulate

    controller = task["controller"]
    if isinstance(controller, str):
        controller = paper_controller(controller, inertia_est=task["inertia_est"])
    params = JointParameters.batch(**task["parameters"])
    with warnings.catch_warnings(record=True) as caught:  # returned, so that a worker prints nothing itself
        warnings.simplefilter("always")
        result = simulate(controller, params, task["trajectory"], seed=task["seed"], record=False, **task["options"])
    return result.metrics.to_dict() | {"peak_forces_N": result.metrics.peak_forces_N,
                                       "warnings": [(w.category, str(w.message)) for w in caught]}


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Per-sample parameters and, per controller, per-sample metrics and their summary."""

    samples: int
    seed: int
    parameters: dict = field(repr=False)
    metrics: dict = field(repr=False)
    executor: str = ""

    def summary(self) -> dict:
        """:func:`summarise` of every controller's metrics.

        Returns
        -------
        dict
        """
        return {name: summarise(m) for name, m in self.metrics.items()}

    def to_dict(self) -> dict:
        """The campaign as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"samples": self.samples, "seed": self.seed, "executor": self.executor, "summary": self.summary(),
                "parameters": self.parameters,
                "metrics": {n: {k: v for k, v in m.items()} for n, m in self.metrics.items()}}

    def __str__(self) -> str:
        lines = [f"Monte Carlo, {self.samples} samples (seed {self.seed}, {self.executor}):"]
        for name, s in self.summary().items():
            q = s["rms_error_rad_quantiles"]
            lines.append(f"  {name}: {100 * s['stable_fraction']:.1f} % stable; RMS error (stable runs) "
                         f"5/50/95 % = {q[0]:.3g} / {q[1]:.3g} / {q[2]:.3g} rad")
        return "\n".join(lines)


def require_campaign_fits(samples: int, controllers: int, *, duration: float, rate_hz: float = 1000.0,
                          executor=None, chunk_size: int = 50, name: str = "samples") -> None:
    """Refuse a campaign of ``samples`` joints per controller beyond this machine (:mod:`studies.resources`).

    Parameters
    ----------
    samples, controllers : int
        Joints per controller, and controllers.
    duration, rate_hz : float
        Simulated time (s) and sample rate (Hz) of each run.
    executor : optional
        Its ``worker_count`` divides the time (by CPUs, not processes).
    chunk_size : int
        Joints per task.
    name : str
        The argument named in the message.
    """
    from studies.montecarlo.executors import max_workers

    rate_hz = require_positive("rate_hz", rate_hz)
    steps = require_positive("duration", duration) * rate_hz
    chunk = min(chunk_size, samples)
    chunks = controllers * math.ceil(samples / chunk)
    parallel = min(getattr(executor, "worker_count", 1), max_workers() // 4)  # CPUs, not processes
    require_resources(name, samples, what=f"{chunks} chunks of {chunk} joints, {steps:.0f} steps each",
                      memory_bytes=samples * _SAMPLE_BYTES * (1 + controllers),
                      seconds=chunks * simulation_seconds(steps, chunk) / parallel)


def summarise(metrics: dict) -> dict:
    """Stable fraction and quantiles (5, 50, 95 %) of the metrics over the stable runs.

    Parameters
    ----------
    metrics : dict
        Per-sample metrics of one controller (:meth:`TrackingMetrics.to_dict` and the peak forces).

    Returns
    -------
    dict
        Stable fraction, verdict counts, quantiles of the RMS and maximum errors and peak forces,
        mean saturated fraction; quantiles are inf when no run is stable.
    """
    stable = np.asarray(metrics["stable"], dtype=bool)
    rms = np.asarray(metrics["rms_error_rad"], dtype=float)[stable]
    mx = np.asarray(metrics["max_error_rad"], dtype=float)[stable]
    peak = np.max(np.asarray(metrics["peak_forces_N"], dtype=float), axis=1)[stable]
    sat = np.asarray(metrics["saturated_fraction"], dtype=float)[stable]

    def q(x):
        return [float(v) for v in np.quantile(x, _QUANTILES)] if x.size else [math.inf] * len(_QUANTILES)

    verdicts, counts = np.unique(np.asarray(metrics["verdict"]), return_counts=True)
    return {"stable_fraction": float(stable.mean()) if stable.size else 0.0,
            "verdicts": {str(v): int(c) for v, c in zip(verdicts, counts)},
            "quantiles": list(_QUANTILES), "rms_error_rad_quantiles": q(rms), "max_error_rad_quantiles": q(mx),
            "peak_force_N_quantiles": q(peak), "saturated_fraction_mean": float(sat.mean()) if sat.size else 0.0}


def monte_carlo(controllers=("hinf", "pid"), *, samples: int, trajectory, duration: float,
                uncertainty: Uncertainty = Uncertainty(), inertia_est: float = 0.71, seed: int = 0,
                executor=None, chunk_size: int = 50, progress: bool | None = None, **options) -> MonteCarloResult:
    """Simulate every controller on ``samples`` random joints (module docstring).

    Parameters
    ----------
    controllers : sequence of str, or dict of str to JointController
        Paper controller names (each designed for ``inertia_est``), or controllers by name (a study's).
    samples : int
        Number of random joints (>= 1).
    trajectory
        A :mod:`studies.simulation.trajectories` object.
    duration : float
        Simulated time per run (s).
    uncertainty : Uncertainty
        The distributions of the joints' parameters.
    inertia_est : float
        I_hat of every controller.
    seed : int
        Seeds the parameters and the noise; results depend on ``seed`` and ``chunk_size`` only.
    executor : optional
        From :func:`studies.montecarlo.executors.make_executor`; default serial.
    chunk_size : int
        Joints per task.
    progress : bool or None
        Progress bar (None: only on a terminal).
    **options
        Passed to :func:`studies.simulation.joint.simulate`.

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    InvalidArgumentError
        For a bad count or option.
    """
    from studies.montecarlo.executors import SerialExecutor, progress_bar

    samples, chunk_size = require_count("samples", samples), require_count("chunk_size", chunk_size)
    executor = SerialExecutor() if executor is None else executor
    require_campaign_fits(samples, len(controllers), duration=duration, rate_hz=options.get("rate_hz", 1000.0),
                          executor=executor, chunk_size=chunk_size)
    root = np.random.SeedSequence(seed)
    param_seq, noise_seq = root.spawn(2)
    params = uncertainty.draw(np.random.default_rng(param_seq), samples, inertia_est)
    starts = list(range(0, samples, chunk_size))
    noise_seeds = noise_seq.spawn(len(starts))
    options = dict(options, duration=duration)
    designs = controllers if isinstance(controllers, dict) else {name: name for name in controllers}
    tasks = [{"controller": design, "inertia_est": inertia_est, "trajectory": trajectory, "options": options,
              "seed": noise_seeds[i], "parameters": {k: v[s:s + chunk_size] for k, v in params.items()}}
             for design in designs.values() for i, s in enumerate(starts)]
    sizes = [len(t["parameters"]["inertia"]) for t in tasks]
    with progress_bar(sum(sizes), description="montecarlo", enabled=progress) as bar:
        done = iter(sizes)
        outputs = executor.map(_run_chunk, tasks, progress=lambda n: bar.update(next(done, chunk_size)))
    for category, message in dict.fromkeys(w for out in outputs for w in out.pop("warnings", ())):
        warnings.warn(message, category, stacklevel=2)  # once each, in this process
    metrics = {}
    for c, name in enumerate(designs):
        parts = outputs[c * len(starts):(c + 1) * len(starts)]
        metrics[name] = {key: np.concatenate([np.asarray(p[key]) for p in parts]) for key in parts[0]}
    return MonteCarloResult(samples=samples, seed=seed, parameters=params, metrics=metrics, executor=str(executor))
