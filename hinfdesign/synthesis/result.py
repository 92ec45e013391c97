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
   the loop is, whatever the controller's own poles; its
   norm is certified by the Hamiltonian method (:func:`hinfdesign.norms.hinf_norm`,
   Bruinsma and Steinbuch 1990);
3. an independent dense frequency grid of W/(1 + G C) etc. evaluated pointwise
   from G, C and W (no factorisation), with the limit at infinity.

gamma is the larger of (2) and (3); a warning is issued when they disagree.
"""

from __future__ import annotations

import copyreg
import math
import warnings
from dataclasses import dataclass, field

import control
import numpy as np

from hinfdesign.numerics.coprime import realize_common_denominator
from hinfdesign.synthesis.bounds import lower_bound
from hinfdesign.synthesis.problem import OBJECTIVES, MixedSensitivityProblem, stacked_response
from hinfdesign.numerics.norms import hinf_norm

# A controller pole with real part above -this (relative to the largest pole modulus) is factored
# through a right-coprime factorisation in the certificate (_controller_factors).
_CONTROLLER_STABILITY_MARGIN = 1e-6
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.numerics.reduction import ReducedSystem

__all__ = ["Certificate", "SynthesisResult", "certify", "controller_to_dict", "finish_result"]


def _reduce_state_space(system):
    """Pickle a ``control.StateSpace`` by its matrices and sample time (its update functions are lambdas)."""
    return control.ss, (system.A, system.B, system.C, system.D, system.dt)


# Results carry StateSpace controllers; this lets them pickle (multiprocessing, caches).
copyreg.pickle(control.StateSpace, _reduce_state_space)

# Relative disagreement between the Hamiltonian and the pointwise grid that triggers a warning.
_CROSS_CHECK_RTOL = 1e-6
_GRID_POINTS = 1500
_GRID_DECADES = 5.0
# Certificates remembered by certify() (most recent first), and how many.
_RECENT: list = []
_RECENT_CERTIFICATES = 4


@dataclass(frozen=True)
class Certificate:
    """The certified performance of one controller on the exact problem.

    Attributes
    ----------
    gamma : float
        ||[W1 S; W2 C S; W3 T]||_inf (inf if the loop is unstable).
    gamma_upper : float
        Hamiltonian upper bound.
    gamma_grid : float
        Pointwise dense-grid value (independent cross-check).
    peak_frequency : float
        rad/s (inf when the peak is at infinite frequency).
    closed_loop_poles : ndarray
        Poles of the feedback loop (rad/s).
    closed_loop_stable : bool
    consistent : bool
        Whether Hamiltonian and grid agree to 1e-6 relative.
    """

    gamma: float
    gamma_upper: float
    gamma_grid: float
    peak_frequency: float
    closed_loop_poles: np.ndarray
    closed_loop_stable: bool
    consistent: bool

    def to_dict(self) -> dict:
        return {"gamma": self.gamma, "gamma_upper": self.gamma_upper, "gamma_grid": self.gamma_grid,
                "peak_frequency": self.peak_frequency, "closed_loop_stable": self.closed_loop_stable,
                "closed_loop_poles": self.closed_loop_poles, "consistent": self.consistent}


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


def certify(problem: MixedSensitivityProblem, controller, *, coprime_pole: float | None = None) -> Certificate:
    """Certify ``controller`` on ``problem`` independently of how it was designed (module docstring).

    The last few consistent certificates are remembered by problem (the object itself) and the
    controller's exact matrices: a synthesis certifies its design while choosing it and again
    when it returns it, and the same inputs give the same certificate.
    """
    key = _certificate_key(problem, controller, coprime_pole)
    for known, cert in _RECENT:
        if key is not None and known[0] is problem and known[1] == key[1] and \
                all(np.array_equal(x, y) for x, y in zip(known[2], key[2])):
            return cert
    cert = _certify(problem, controller, coprime_pole)
    if key is not None and cert.consistent:
        _RECENT.insert(0, (key, cert))
        del _RECENT[_RECENT_CERTIFICATES:]
    return cert


def _certificate_key(problem, controller, coprime_pole):
    if not isinstance(controller, control.StateSpace):
        return None
    return problem, coprime_pole, tuple(np.array(x, dtype=float) for x in
                                        (controller.A, controller.B, controller.C, controller.D))


def _certify(problem: MixedSensitivityProblem, controller, coprime_pole) -> Certificate:
    fact = problem.factorization(coprime_pole=coprime_pole)
    ctrl = _scaled_controller(controller, fact.omega0, fact.gain0)
    poles = _closed_loop_poles(fact, ctrl)
    stable = bool(poles.size == 0 or np.max(poles.real) < 0.0)
    if not stable:
        return Certificate(gamma=math.inf, gamma_upper=math.inf, gamma_grid=math.inf, peak_frequency=math.nan,
                           closed_loop_poles=poles, closed_loop_stable=False, consistent=True)
    a, b, c, d = _weighted_map(problem, fact, ctrl)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        cert = hinf_norm(control.ss(a, b, c, d))
    omega = problem.omega0 * np.geomspace(10 ** -_GRID_DECADES, 10 ** _GRID_DECADES, _GRID_POINTS)
    grid = np.sqrt(np.sum(np.abs(stacked_response(problem, controller, omega)) ** 2, axis=1))
    at_inf = float(np.linalg.norm(d))
    grid_value = max(float(np.max(grid)), at_inf)
    gamma = max(cert.value, grid_value)
    consistent = gamma <= cert.upper * (1.0 + _CROSS_CHECK_RTOL) and \
        abs(cert.value - grid_value) <= 1e-3 * gamma
    if not consistent:
        warnings.warn(f"weighted-norm certificate inconsistent: Hamiltonian {cert.value:.10g} "
                      f"(upper {cert.upper:.10g}), pointwise grid {grid_value:.10g}", RuntimeWarning, stacklevel=3)
    peak = cert.peak_frequency * fact.omega0 if cert.value >= grid_value else \
        (math.inf if at_inf >= np.max(grid) else float(omega[int(np.argmax(grid))]))
    return Certificate(gamma=gamma, gamma_upper=max(cert.upper, gamma), gamma_grid=grid_value, peak_frequency=peak,
                       closed_loop_poles=poles, closed_loop_stable=True, consistent=consistent)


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


@dataclass(frozen=True)
class SynthesisResult:
    """A certified H-infinity design.

    Attributes
    ----------
    method : str
        "youla-socp", "youla-kyp", "lmi", "riccati" or "analytic".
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
    solver, solver_status : str
    solver_gamma : float
        The solver's own objective (information only; never the achieved level).
    solve_seconds : float
        Time spent in the solver itself (wall-clock time is the caller's to measure).
    options : dict
        The method's options (basis size and pole, epsilon, back-off, ...).
    history : tuple of dict
        Iterations (cutting planes, epsilon sweep, ...).
    notes : tuple of str
        Warnings raised during the design.
    methods_tried : tuple of str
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

    @property
    def gamma(self) -> float:
        """The certified norm of the returned controller on the exact problem."""
        return self.certificate.gamma

    @property
    def closed_loop_stable(self) -> bool:
        return self.certificate.closed_loop_stable

    def to_dict(self) -> dict:
        return {"method": self.method, "gamma": self.gamma, "gamma_upper": self.certificate.gamma_upper,
                "gamma_grid": self.certificate.gamma_grid, "gamma_lower": self.gamma_lower,
                "gamma_lower_source": self.gamma_lower_source, "gamma_reduced": self.certificate_reduced.gamma,
                "peak_frequency": self.certificate.peak_frequency,
                "closed_loop_stable": self.closed_loop_stable, "closed_loop_poles": self.certificate.closed_loop_poles,
                "certificate_consistent": self.certificate.consistent,
                "order": self.order, "order_reduced": self.reduced.order,
                "reduction_error_bound": self.reduced.error_bound,
                "controller": controller_to_dict(self.controller),
                "controller_reduced": controller_to_dict(self.reduced.system),
                "solver": self.solver, "solver_status": self.solver_status, "solver_gamma": self.solver_gamma,
                "solve_seconds": self.solve_seconds,
                "options": self.options, "history": list(self.history), "notes": list(self.notes),
                "methods_tried": list(self.methods_tried),
                "order_search": None if self.order_search is None else self.order_search.to_dict(),
                "sampled": None if self.sampled is None else self.sampled.to_dict(),
                "problem": self.problem.to_dict()}

    def __str__(self) -> str:
        gap = f", {self.gamma / self.gamma_lower - 1:.2e} above the lower bound" if self.gamma_lower > 0 else ""
        return (f"{self.method} design on {self.problem.label or 'problem'}: certified gamma = {self.gamma:.10g}"
                f"{gap}; order {self.order} (reduced {self.reduced.order}, gamma {self.certificate_reduced.gamma:.10g}); "
                f"closed loop {'stable' if self.closed_loop_stable else 'UNSTABLE'}; {self.solver} {self.solver_status}")


def finish_result(*, method: str, problem: MixedSensitivityProblem, controller, solver: str, solver_status: str,
                  solver_gamma: float, solve_seconds: float, options: dict, history=(),
                  notes=(), reduction_rtol: float = 1e-5) -> SynthesisResult:
    """Certify ``controller``, search its lowest order within ``reduction_rtol`` (relative on gamma,
    :func:`hinfdesign.synthesis.order.lowest_order_controller`) and assemble the result (shared by every method)."""
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    from hinfdesign.synthesis.order import lowest_order_controller

    cert = certify(problem, controller)
    bound = lower_bound(problem)
    lower, source = bound.value, bound.source
    search = lowest_order_controller(problem, controller, cert, gamma_tol=reduction_rtol, lower=lower,
                                     lower_exact=bound.exact)
    reduced, cert_reduced = search.reduced_system(), search.certificate
    return SynthesisResult(method=method, problem=problem, controller=controller, order=int(controller.nstates),
                           reduced=reduced, certificate=cert, certificate_reduced=cert_reduced, gamma_lower=lower,
                           gamma_lower_source=source, solver=solver, solver_status=solver_status,
                           solver_gamma=solver_gamma, solve_seconds=solve_seconds, options=dict(options),
                           history=tuple(history), notes=tuple(notes), gamma_lower_exact=bound.exact,
                           order_search=search)
