r"""The one result type of every numerical H-infinity synthesis, and its independent certification.

A solver's own gamma is never reported as the achieved level. :func:`certify`
takes the problem and the returned controller only and computes

1. the closed-loop poles of the feedback loop of G and C (state space) and
   the stability verdict;
2. the exact weighted closed-loop map, with the weights' imaginary-axis poles
   cancelled exactly through the coprime factors of the plant
   (Zhou, Doyle and Glover 1996, Sec. 5.4):

       [W1 S; W2 C S; W3 T] = [W1 M Mc; W2 M Nc; W3 N Nc] (M Mc + N Nc)^-1,

   with C = Nc Mc^-1 a right-coprime factorisation of the controller (Mc = 1
   for a stable one), every factor stable, so the realisation is stable iff
   the loop is, whatever the controller's own poles; its norm is certified by
   the Hamiltonian method (:func:`hinfdesign.numerics.norms.hinf_norm`,
   Bruinsma and Steinbuch 1990), seeded by a coarse grid of the pointwise map;
3. one independent check: W/(1 + G C) etc. evaluated pointwise from G, C
   and W (no factorisation, :func:`~hinfdesign.synthesis.problem.stacked_response`)
   at the seed grid and at the Hamiltonian's peak.

When the check disagrees with the Hamiltonian by more than
``CONSISTENCY_RTOL`` (the realisation of (2) is ill-conditioned, e.g. near a
pole-zero cancellation), the pointwise map is maximised locally around both
candidate peaks in ``EXTENDED_DIGITS``-digit arithmetic
(:func:`hinfdesign.numerics.norms.extended_precision_peak`) and that value is
gamma (``arbitrated``), never the larger of two disagreeing float64 numbers.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, fields, is_dataclass

import control
import numpy as np

from hinfdesign._convex import single_threaded_blas
from hinfdesign.numerics.coprime import realize_common_denominator
from hinfdesign.numerics.norms import (CONSISTENCY_RTOL, GridPeak, extended_precision_peak, hinf_norm,
                                       seed_frequencies)
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.numerics.reduction import ReducedSystem
from hinfdesign.solver_status import synthesis_status
from hinfdesign.synthesis.problem import (OBJECTIVES, MixedSensitivityProblem, stacked_gain_extended,
                                          stacked_response)

__all__ = ["Certificate", "SynthesisResult", "certify", "controller_to_dict", "finish_result",
           "DEFAULT_REDUCTION_RTOL"]

# A controller pole with real part above -this (relative to the largest pole modulus, at least 1 in scaled
# units) is factored through a right-coprime factorisation in the certificate (_controller_factors).
_CONTROLLER_STABILITY_MARGIN = 1e-6
#: The relative loss of certified gamma the lowest-order controller may cost (every method's default;
#: :mod:`hinfdesign.synthesis.order`).
DEFAULT_REDUCTION_RTOL = 1e-3
# A gain at 0 or inf is checked at omega0 divided or multiplied by this: a rational map is then within
# ~1/_LIMIT_FACTOR relative of its limit, below CONSISTENCY_RTOL.
_LIMIT_FACTOR = 1e9


@dataclass(frozen=True, repr=False)
class Certificate:
    """The certified performance of one controller on the exact problem.

    Attributes
    ----------
    gamma : float
        ||[W1 S; W2 C S; W3 T]||_inf (inf if the loop is unstable).
    gamma_upper : float
        Hamiltonian upper bound (of the realisation; equal to gamma when ``arbitrated``).
    gamma_pointwise : float
        The pointwise map's gain at ``peak_frequency`` (float64, independent of the realisation).
    peak_frequency : float
        rad/s (inf when the peak is at infinite frequency).
    closed_loop_poles : ndarray
        Poles of the feedback loop (rad/s).
    closed_loop_stable : bool
    consistent : bool
        Whether the Hamiltonian and the pointwise check agree to ``CONSISTENCY_RTOL`` in float64.
    arbitrated : bool
        Whether gamma is the extended-precision arbitration (module docstring).
    """

    gamma: float
    gamma_upper: float
    gamma_pointwise: float
    peak_frequency: float
    closed_loop_poles: np.ndarray
    closed_loop_stable: bool
    consistent: bool
    arbitrated: bool = False

    def __repr__(self) -> str:
        how = ", arbitrated" if self.arbitrated else ""
        return (f"Certificate(gamma={self.gamma:.10g}, peak_frequency={self.peak_frequency:.6g}, "
                f"stable={self.closed_loop_stable}, consistent={self.consistent}{how})")

    def to_dict(self) -> dict:
        return {"gamma": self.gamma, "gamma_upper": self.gamma_upper, "gamma_pointwise": self.gamma_pointwise,
                "peak_frequency": self.peak_frequency, "closed_loop_stable": self.closed_loop_stable,
                "closed_loop_poles": self.closed_loop_poles, "consistent": self.consistent,
                "arbitrated": self.arbitrated}


def _ss(a, b, c, d):
    return tuple(np.atleast_2d(np.asarray(x, dtype=float)) for x in (a, b, c, d))


def _scaled_controller(controller, omega0: float, gain0: float):
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    a, b, c, d = (np.asarray(x, dtype=float) for x in (controller.A, controller.B, controller.C, controller.D))
    return a / omega0, b / omega0, c * gain0, d * gain0


def _closed_loop_poles(fact, ctrl) -> np.ndarray:
    ag, bg, cg, dg = realize_common_denominator([fact.n], fact.d)
    ac, bc, cc, dc = ctrl
    # u = C e, e = -y, y = G u  ->  well-posed iff 1 + Dg Dc != 0
    e = 1.0 / (1.0 + float(dg[0, 0] * dc[0, 0]))
    a = np.block([[ag - e * bg @ dc @ cg, e * bg @ cc],
                  [-e * bc @ cg, ac - e * bc @ dg @ cc]])
    return np.linalg.eigvals(a) * fact.omega0 if a.size else np.zeros(0, dtype=complex)


def _stabilising_feedback(a, b, margin: float) -> np.ndarray:
    """K with A - B K stable, acting on A's unstable modes only (ordered real Schur form, then LQR).

    With Z^T A Z = [[T11, T12], [0, T22]], T11 holding the eigenvalues with Re < -margin,
    K = [0, K2] Z^T gives Z^T (A - B K) Z = [[T11, T12 - B1 K2], [0, T22 - B2 K2]], so only the
    small block T22 needs a stabilising LQR gain (Zhou, Doyle and Glover 1996, Sec. 5.4).
    """
    import scipy.linalg

    t, z, stable_count = scipy.linalg.schur(a, output="real", sort=lambda re, im: re < -margin)
    b_rot = z.T @ b
    t22, b2 = t[stable_count:, stable_count:], b_rot[stable_count:]
    k2, _, _ = control.lqr(t22, b2, np.eye(t22.shape[0]), np.eye(1))
    k_rot = np.zeros((1, a.shape[0]))
    k_rot[:, stable_count:] = np.asarray(k2, dtype=float)
    return k_rot @ z.T


def _controller_factors(ctrl):
    """Right-coprime factors C = Nc Mc^-1 over RH-inf sharing one state (Zhou, Doyle and Glover 1996, Thm 5.9).

    With a state feedback K that makes A_c - B_c K stable,
    Mc = (A_c - B_c K, B_c, -K, 1) and Nc = (A_c - B_c K, B_c, C_c - D_c K, D_c).
    A stable controller keeps K = 0 (Mc = 1, Nc = C). Returns (a_k, b_k, c_mc, d_mc, c_nc, d_nc).
    """
    ac, bc, cc, dc = ctrl
    nc = ac.shape[0]
    if nc == 0:
        return ac, bc, np.zeros((1, 0)), np.ones((1, 1)), cc, dc
    eig = np.linalg.eigvals(ac)
    if np.max(eig.real) < -_CONTROLLER_STABILITY_MARGIN * max(1.0, float(np.max(np.abs(eig)))):
        k = np.zeros((1, nc))
    else:
        k = _stabilising_feedback(ac, bc, _CONTROLLER_STABILITY_MARGIN * max(1.0, float(np.max(np.abs(eig)))))
    a_k = ac - bc @ k
    return a_k, bc, -k, np.ones((1, 1)), cc - dc @ k, dc


def _weighted_map(problem: MixedSensitivityProblem, fact, ctrl):
    """State space (scaled) of [W1 M Mc; W2 M Nc; W3 N Nc] D^-1 with D = M Mc + N Nc (module docstring, item 2).

    C = Nc Mc^-1 (:func:`_controller_factors`), so S = M Mc D^-1, C S = M Nc D^-1 and
    T = N Nc D^-1, every factor stable: the realisation is stable iff the loop is,
    also for a controller with unstable or integrating poles. One realisation with
    shared states [x_k (Mc, Nc), x_m (M on Mc), x_n (N on Nc)]; p = Mc D^-1 w and
    q = Nc D^-1 w are read off its states, and the weight factors (W1 M on p,
    W2 M and W3 N on q) follow.
    """
    weights = problem.scaled_weights(fact)
    am, bm, cm, dm = realize_common_denominator([fact.d, fact.n], fact.f)
    a_k, b_k, c_mc, d_mc, c_nc, d_nc = _controller_factors(ctrl)
    nf, nk = am.shape[0], a_k.shape[0]
    zeros = np.zeros
    a_d = np.block([[a_k, zeros((nk, nf)), zeros((nk, nf))],
                    [bm @ c_mc, am, zeros((nf, nf))],
                    [bm @ c_nc, zeros((nf, nf)), am]])
    b_d = np.vstack([b_k, bm @ d_mc, bm @ d_nc])
    c_d = np.hstack([dm[:1] @ c_mc + dm[1:2] @ c_nc, cm[:1], cm[1:2]])
    d_d = float((dm[:1] @ d_mc + dm[1:2] @ d_nc)[0, 0])
    # v = D^-1 w = (w - c_d x)/d_d
    a_l = a_d - b_d @ c_d / d_d
    b_l = b_d / d_d
    select_k = np.hstack([np.eye(nk), zeros((nk, 2 * nf))]) if nk else zeros((0, nk + 2 * nf))
    c_p = c_mc @ select_k - d_mc @ c_d / d_d
    d_p = d_mc / d_d
    c_q = c_nc @ select_k - d_nc @ c_d / d_d
    d_q = d_nc / d_d
    n_l = a_l.shape[0]
    factors = []
    for name in OBJECTIVES:
        if name not in weights:
            continue
        wn, wd = weights[name]
        if name == "w3_t":
            num, den = fact.weight_times_n(wn, wd, name="w3")
        else:
            num, den = fact.weight_times_m(wn, wd, name=name[:2])
        source = (c_p, d_p) if name == "w1_s" else (c_q, d_q)
        factors.append((_ss(*realize_common_denominator([num], den)), source))
    sizes = [f[0][0].shape[0] for f in factors]
    n_total = n_l + sum(sizes)
    a = np.zeros((n_total, n_total))
    a[:n_l, :n_l] = a_l
    b = np.zeros((n_total, 1))
    b[:n_l] = b_l
    c = np.zeros((len(factors), n_total))
    d = np.zeros((len(factors), 1))
    offset = n_l
    for i, ((af, bf, cf, df), (c_src, d_src)) in enumerate(factors):
        sl = slice(offset, offset + sizes[i])
        a[sl, sl] = af
        a[sl, :n_l] = bf @ c_src
        b[sl] = bf @ d_src
        c[i, :n_l] = (df @ c_src)[0]
        c[i, sl] = cf[0]
        d[i] = (df @ d_src)[0]
        offset += sizes[i]
    return a, b, c, d


@single_threaded_blas
def certify(problem: MixedSensitivityProblem, controller, *, coprime_pole: float | None = None) -> Certificate:
    """Certify ``controller`` on ``problem`` independently of how it was designed (module docstring).

    Parameters
    ----------
    problem : MixedSensitivityProblem
    controller : control.StateSpace or control.TransferFunction
        C(s) for u = C (r - y), physical units.
    coprime_pole : float, optional
        The plant factorisation's pole (rad/s) for the realisation of item 2; the value does not depend on it.
    """
    fact = problem.factorization(coprime_pole=coprime_pole)
    ctrl = _scaled_controller(controller, fact.omega0, fact.gain0)
    poles = _closed_loop_poles(fact, ctrl)
    stable = bool(poles.size == 0 or np.max(poles.real) < 0.0)
    if not stable:
        return Certificate(gamma=math.inf, gamma_upper=math.inf, gamma_pointwise=math.inf, peak_frequency=math.nan,
                           closed_loop_poles=poles, closed_loop_stable=False, consistent=True)
    omega0 = fact.omega0

    def pointwise(omega):
        return np.sqrt(np.sum(np.abs(stacked_response(problem, controller, omega)) ** 2, axis=1))

    # the seed grid in rad/s; 0 is left out (the pointwise formula meets the weights' integrators there)
    omega = seed_frequencies(poles)
    omega = omega[omega > 0]
    gains = pointwise(omega)
    k = int(np.nanargmax(gains))
    seed = GridPeak(gain=float(gains[k]), frequency=float(omega[k]) / omega0)
    built = []

    def extended(omega):  # the extended-precision map, built (mpmath imported) only if an arbitration needs it
        if not built:
            built.append(stacked_gain_extended(problem, controller))
        return built[0](omega)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ham = hinf_norm(tuple(np.atleast_2d(x) for x in _weighted_map(problem, fact, ctrl)), seed=seed,
                        extended_gain=lambda w: extended(w * omega0))
    peak = ham.peak_frequency * omega0
    at_peak = _pointwise_at(problem, controller, peak, pointwise)
    if not ham.arbitrated and abs(at_peak - ham.value) <= CONSISTENCY_RTOL * ham.value:
        return Certificate(gamma=ham.value, gamma_upper=ham.upper, gamma_pointwise=at_peak, peak_frequency=peak,
                           closed_loop_poles=poles, closed_loop_stable=True, consistent=True)
    # the realisation and the pointwise map disagree: arbitrate on the pointwise map (module docstring)
    # (a peak at s = 0 is searched from just inside, where the weights' integrators leave the formula defined)
    candidates = [w if w > 0 else problem.omega0 / _LIMIT_FACTOR for w in (peak, seed.frequency * omega0)]
    best = extended_precision_peak(extended, candidates, float_gain=pointwise)
    return Certificate(gamma=best.gain, gamma_upper=best.gain, gamma_pointwise=at_peak, peak_frequency=best.frequency,
                       closed_loop_poles=poles, closed_loop_stable=True, consistent=False, arbitrated=True)


def _pointwise_at(problem, controller, omega: float, pointwise) -> float:
    """The pointwise map's gain at one frequency (rad/s); at infinity its limit, from the proper parts."""
    if math.isfinite(omega) and omega > 0:
        return float(pointwise(np.array([omega]))[0])
    # a gain at 0 or inf: evaluate just inside, where the rational functions are analytic
    inside = _LIMIT_FACTOR * problem.omega0 if math.isinf(omega) else problem.omega0 / _LIMIT_FACTOR
    return float(pointwise(np.array([inside]))[0])


def controller_to_dict(system) -> dict:
    """A, B, C, D of exactly the realisation given (the certified one) and its num/den.

    No re-balancing or truncation happens here: a realisation changed after
    certification could lose the properties certified (num/den, from the same
    matrices, may lose accuracy at high order).
    """
    if isinstance(system, control.TransferFunction):
        system = control.ss(system)
    if system.nstates:
        num, den = tf_coefficients(control.tf(system))
    else:
        num, den = np.atleast_1d(np.asarray(system.D, dtype=float).ravel()), np.array([1.0])
    return {"order": int(system.nstates), "num": num, "den": den, "A": np.asarray(system.A),
            "B": np.asarray(system.B), "C": np.asarray(system.C), "D": np.asarray(system.D)}


@dataclass(frozen=True, repr=False)
class SynthesisResult:
    """A certified H-infinity design.

    Attributes
    ----------
    method : str
        One of :data:`hinfdesign.synthesis.registry.METHODS` other than "auto": "youla", "lmi", "riccati" or
        "analytic".
    variant : str
        The method's formulation ("socp" or "kyp" for Youla, "" when the method has one).
    problem : MixedSensitivityProblem
    controller : control.StateSpace
        C(s) for u = C (r - y), physical units.
    order : int
        States of ``controller`` as returned.
    reduced : ReducedSystem
        The lowest-order controller within the reduction tolerance (``order_search``).
    certificate, certificate_reduced : Certificate
        Certified performance of the full and reduced controllers (:func:`certify`).
    gamma_lower : float
        A lower bound on the optimal level (0 if the method gives none).
    gamma_lower_source : str
    gamma_lower_exact : bool
        Whether ``gamma_lower`` is the problem's optimum (:func:`hinfdesign.synthesis.bounds.lower_bound`).
    solver : str
    solver_status : str
        One of :data:`hinfdesign.solver_status.SYNTHESIS_STATUSES`.
    solver_gamma : float
        The solver's own objective (information only; never the achieved level).
    solve_seconds : float
        Time spent in the solver itself (wall-clock time is the caller's to measure).
    options : dict
        The options the call used, so that ``synthesize(problem, method=method, **options)`` repeats it.
    outputs : dict
        What the method computed beyond the controller (levels, starts, coefficients, ...).
    history : tuple of dict
        Iterations (cutting planes, epsilon sweep, ...).
    notes : tuple of str
        Warnings raised during the design.
    methods_tried : tuple
        For ``method="auto"``: every method run, with its certified gamma or why it failed.
    order_search : LowestOrder or None
        The lowest-order search that chose ``reduced`` (:mod:`hinfdesign.synthesis.order`).
    sampled : SampledCertificate or None
        The sampled loop of ``reduced`` at a rate, when one was given (:mod:`hinfdesign.synthesis.sampled`).
    """

    method: str
    problem: MixedSensitivityProblem
    controller: control.StateSpace
    order: int
    reduced: ReducedSystem
    certificate: Certificate
    certificate_reduced: Certificate
    gamma_lower: float
    gamma_lower_source: str
    solver: str
    solver_status: str
    solver_gamma: float
    solve_seconds: float
    options: dict = field(default_factory=dict)
    history: tuple = ()
    notes: tuple = ()
    gamma_lower_exact: bool = False
    methods_tried: tuple = ()
    order_search: object = None
    sampled: object = None
    variant: str = ""
    outputs: dict = field(default_factory=dict)

    @property
    def gamma(self) -> float:
        """The certified norm of the returned controller on the exact problem."""
        return self.certificate.gamma

    @property
    def closed_loop_stable(self) -> bool:
        return self.certificate.closed_loop_stable

    def to_dict(self) -> dict:
        return {"method": self.method, "variant": self.variant, "gamma": self.gamma,
                "gamma_upper": self.certificate.gamma_upper, "gamma_pointwise": self.certificate.gamma_pointwise,
                "certificate_arbitrated": self.certificate.arbitrated, "gamma_lower": self.gamma_lower,
                "gamma_lower_source": self.gamma_lower_source, "gamma_lower_exact": self.gamma_lower_exact,
                "gamma_reduced": self.certificate_reduced.gamma,
                "peak_frequency": self.certificate.peak_frequency,
                "closed_loop_stable": self.closed_loop_stable, "closed_loop_poles": self.certificate.closed_loop_poles,
                "certificate_consistent": self.certificate.consistent,
                "order": self.order, "order_reduced": self.reduced.order,
                "reduction_error_bound": self.reduced.error_bound,
                "controller": controller_to_dict(self.controller),
                "controller_reduced": controller_to_dict(self.reduced.system),
                "solver": self.solver, "solver_status": self.solver_status, "solver_gamma": self.solver_gamma,
                "solve_seconds": self.solve_seconds,
                "options": self.options, "outputs": self.outputs, "history": list(self.history),
                "notes": list(self.notes), "methods_tried": list(self.methods_tried),
                "order_search": None if self.order_search is None else self.order_search.to_dict(),
                "sampled": None if self.sampled is None else self.sampled.to_dict(),
                "problem": self.problem.to_dict()}

    def __reduce__(self):
        # pickled by value: python-control's StateSpace holds lambdas, so its systems travel as their matrices
        # (no process-wide copyreg registration)
        return _rebuild, (type(self), {f.name: _to_picklable(getattr(self, f.name)) for f in fields(self)})

    def __repr__(self) -> str:
        name = f"{self.method}-{self.variant}" if self.variant else self.method
        return (f"SynthesisResult(method={name!r}, gamma={self.gamma:.10g}, order={self.order}, "
                f"stable={self.closed_loop_stable}, status={self.solver_status!r})")

    def __str__(self) -> str:
        gap = f", {self.gamma / self.gamma_lower - 1:.2e} above the lower bound" if self.gamma_lower > 0 else ""
        name = f"{self.method} ({self.variant})" if self.variant else self.method
        return (f"{name} design on {self.problem.label or 'problem'}: certified gamma = {self.gamma:.10g}"
                f"{gap}; order {self.order} (reduced {self.reduced.order}, gamma {self.certificate_reduced.gamma:.10g}); "
                f"closed loop {'stable' if self.closed_loop_stable else 'UNSTABLE'}; {self.solver} {self.solver_status}")


@dataclass(frozen=True)
class _PickledStateSpace:
    """A continuous- or discrete-time StateSpace by its matrices and sample time."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: object


@dataclass(frozen=True)
class _PickledDataclass:
    """A frozen dataclass holding systems, by its type and fields."""

    cls: type
    values: dict


def _to_picklable(value):
    if isinstance(value, control.StateSpace):
        return _PickledStateSpace(np.asarray(value.A), np.asarray(value.B), np.asarray(value.C),
                                  np.asarray(value.D), value.dt)
    if is_dataclass(value) and not isinstance(value, type) and any(
            isinstance(getattr(value, f.name), control.StateSpace) for f in fields(value)):
        return _PickledDataclass(type(value), {f.name: _to_picklable(getattr(value, f.name)) for f in fields(value)})
    return value


def _from_picklable(value):
    if isinstance(value, _PickledStateSpace):
        return control.ss(value.a, value.b, value.c, value.d, value.dt)
    if isinstance(value, _PickledDataclass):
        return value.cls(**{k: _from_picklable(v) for k, v in value.values.items()})
    return value


def _rebuild(cls, values: dict):
    return cls(**{k: _from_picklable(v) for k, v in values.items()})


@single_threaded_blas
def finish_result(*, method: str, problem: MixedSensitivityProblem, controller, solver: str, solver_status: str,
                  solver_gamma: float, solve_seconds: float, options: dict, history=(), notes=(),
                  reduction_rtol: float = DEFAULT_REDUCTION_RTOL, certificate: Certificate | None = None,
                  outputs: dict | None = None, variant: str | None = None) -> SynthesisResult:
    """Certify ``controller``, search its lowest order within ``reduction_rtol`` (relative on gamma,
    :func:`hinfdesign.synthesis.order.lowest_order_controller`) and assemble the result (shared by every method).

    ``certificate`` is the controller's :func:`certify` when the caller has it already (it is not recomputed).
    ``method`` may carry its variant after a hyphen ("youla-socp"), which goes to ``variant``.
    """
    from hinfdesign.synthesis.order import lowest_order_controller

    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    method, _, suffix = method.partition("-")
    cert = certificate if certificate is not None else certify(problem, controller)
    bound = problem.interpolation_bound
    # the order reduction: one step, given the full controller and its certificate
    search = lowest_order_controller(problem, controller, cert, gamma_tol=reduction_rtol, lower=bound.value,
                                     lower_exact=bound.exact)
    reduced, cert_reduced = search.reduced_system(), search.certificate
    return SynthesisResult(method=method, variant=variant if variant is not None else suffix, problem=problem,
                           controller=controller, order=int(controller.nstates), reduced=reduced, certificate=cert,
                           certificate_reduced=cert_reduced, gamma_lower=bound.value, gamma_lower_source=bound.source,
                           solver=solver, solver_status=synthesis_status(solver_status), solver_gamma=solver_gamma,
                           solve_seconds=solve_seconds, options=dict(options), outputs=dict(outputs or {}),
                           history=tuple(history), notes=tuple(notes), gamma_lower_exact=bound.exact,
                           order_search=search)
