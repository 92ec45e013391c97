r"""Local fixed-order H-infinity refinement of a SISO controller.

In the spirit of HIFOO (Burke, Henrion, Lewis and Overton, "HIFOO - a MATLAB
package for fixed-order controller design and H-infinity optimization", IFAC
ROCOND 2006) and MATLAB's ``hinfstruct`` (Apkarian and Noll, "Nonsmooth
H-infinity synthesis", IEEE TAC 51(1), 2006): the controller's order is fixed and
its parameters x descend the nonsmooth objective

    J(x) = max over a frequency grid of ||[W1 S; W2 C S; W3 T](j w)||,

from a start (a reduced controller), with the closed loop's stability checked at
every evaluation (an unstable loop is rejected), by adaptive Nelder-Mead as
:mod:`hinfdesign.robust.structured` does, restarted from its end point while it improves. The result is only a candidate,
certified by the caller.

Parametrisation (modal, stable by construction; Zhou, Doyle and Glover 1996, Sec. 3.4):
C(s) = D + sum_i c_i/(s + p_i) + sum_k (e_k s + f_k)/(s^2 + 2 zeta_k w_k s + w_k^2)
+ C_u (sI - A_u)^-1 B_u, with log p_i, log w_k, log zeta_k, the residues and D free and
the controller's own non-stable and slow modes (A_u, B_u: the integral action the weights
ask for, below ``SLOW_FRACTION`` omega0) kept fixed with free output row C_u. An optional ``max_pole`` keeps every pole modulus below it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

from hinfdesign.numerics.coprime import rational_response
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.numerics.reduction import split_modes

__all__ = ["refine_fixed_order", "GridObjective", "clip_poles", "SLOW_FRACTION"]

#: Controller modes slower than this times the problem's frequency scale (integral action and its
#: regularised stand-ins), like its non-stable modes, keep their poles in a refinement.
SLOW_FRACTION = 1e-2

# Modal coordinates are refused when the eigenvector matrix is worse conditioned than this.
_MODAL_CONDITION = 1e8
# Eigenvalues with |Im| below this (relative to |lambda|) are real.
_REAL_RTOL = 1e-9
_EVALUATIONS_PER_PARAMETER = 300
_FATOL_REL = 1e-10
# Nelder-Mead is restarted from its end point (a fresh simplex) while a run improves J by more than
# this (relative), at most _RESTARTS times: a collapsed simplex stalls on a nonsmooth max (Lagarias et al. 1998).
_RESTARTS = 8
_RESTART_RTOL = 1e-4


@dataclass(frozen=True)
class _Modal:
    """The split of a start controller into the parameter vector and what stays fixed."""

    real_poles: int
    pairs: int
    a_u: np.ndarray
    b_u: np.ndarray
    omega0: float


def _modal_start(controller, omega0: float):
    a, b, c, d = (np.asarray(x, dtype=float) for x in (controller.A, controller.B, controller.C, controller.D))
    slow = SLOW_FRACTION * omega0
    (a_s, b_s, c_s, d_s), (a_u, b_u, c_u) = split_modes(a, b, c, d,
                                                        lambda re, im: re < 0.0 and np.hypot(re, im) >= slow)
    x, logs = [], []
    reals, pairs = [], []
    if a_s.shape[0]:
        lam, vecs = np.linalg.eig(a_s)
        if np.linalg.cond(vecs) > _MODAL_CONDITION:
            return None
        residues = (c_s @ vecs).ravel() * np.linalg.solve(vecs, b_s).ravel()
        for value, residue in zip(lam, residues):
            if abs(value.imag) <= _REAL_RTOL * abs(value):
                reals.append((-value.real, residue.real))
            elif value.imag > 0:
                pairs.append((abs(value), -value.real / abs(value), 2 * residue.real,
                              -2 * (residue * np.conj(value)).real))
    for pole, residue in reals:
        x += [math.log(pole / omega0), residue / omega0]
        logs += [True, False]
    for wn, zeta, e, f in pairs:
        x += [math.log(wn / omega0), math.log(zeta), e, f / omega0]
        logs += [True, True, False, False]
    x += list(c_u.ravel()) + [float(d_s[0, 0])]
    logs += [False] * (c_u.size + 1)
    return _Modal(real_poles=len(reals), pairs=len(pairs), a_u=a_u, b_u=b_u, omega0=omega0), np.array(x), \
        np.array(logs)


def _state_space(modal: _Modal, x: np.ndarray) -> control.StateSpace:
    blocks_a, blocks_b, blocks_c = [], [], []
    w0, i = modal.omega0, 0
    for _ in range(modal.real_poles):
        blocks_a.append(np.array([[-w0 * math.exp(x[i])]]))
        blocks_b.append(np.array([[1.0]]))
        blocks_c.append(np.array([[w0 * x[i + 1]]]))
        i += 2
    for _ in range(modal.pairs):
        wn, zeta = w0 * math.exp(x[i]), math.exp(x[i + 1])
        blocks_a.append(np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]]))
        blocks_b.append(np.array([[0.0], [1.0]]))
        blocks_c.append(np.array([[w0 * x[i + 3], x[i + 2]]]))
        i += 4
    nu = modal.a_u.shape[0]
    if nu:
        blocks_a.append(modal.a_u)
        blocks_b.append(modal.b_u)
        blocks_c.append(x[i:i + nu].reshape(1, nu))
    i += nu
    if not blocks_a:
        return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[x[i]]])
    return control.ss(scipy.linalg.block_diag(*blocks_a), np.vstack(blocks_b), np.hstack(blocks_c), [[x[i]]])


def clip_poles(controller, max_pole: float, omega0: float) -> control.StateSpace | None:
    """``controller`` with each stable pole faster than ``max_pole`` moved to it, every mode's DC gain kept.

    A real mode c/(s + p) becomes c (p'/p)/(s + p'), a pair (e s + f)/(s^2 + 2 zeta w s + w^2) is
    scaled in frequency to w' (zeta kept; e w'/w, f (w'/w)^2), with p', w' = ``max_pole``: a start
    inside a pole band for :func:`refine_fixed_order`. None without a well-conditioned modal form.
    """
    controller = control.ss(controller)
    start = _modal_start(controller, omega0)
    if start is None:
        return None
    modal, x, _ = start
    x = x.copy()
    edge = math.log(max_pole / omega0) - 1e-9  # just inside, whatever the rounding of exp(log)
    i = 0
    for _ in range(modal.real_poles):
        if x[i] > edge:
            x[i + 1] *= math.exp(edge - x[i])
            x[i] = edge
        i += 2
    for _ in range(modal.pairs):
        if x[i] > edge:
            ratio = math.exp(edge - x[i])
            x[i + 2] *= ratio
            x[i + 3] *= ratio * ratio
            x[i] = edge
        i += 4
    return _state_space(modal, x)


class GridObjective:
    """J(C) = max over ``omega`` of ||[W1 S; W2 C S; W3 T](j w)|| for a controller C (state space).

    inf for a loop that is not stable or a controller pole beyond ``max_pole``; for a stable
    loop every grid value is a lower bound on the certified norm, so J screens candidates
    before their certificate.
    """

    def __init__(self, problem, omega, *, max_pole: float | None = None):
        self.problem, self.max_pole = problem, max_pole
        self.omega = np.asarray(omega, dtype=float)
        self.g = rational_response(*tf_coefficients(problem.plant), self.omega)
        self.w = {name: rational_response(*tf_coefficients(weight), self.omega)
                  for name, weight in problem.weights().items()}
        plant = control.ss(problem.plant)
        self.plant = tuple(np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))

    def stable(self, k: control.StateSpace) -> bool:
        """Whether the loop is stable and every pole of ``k`` within ``max_pole``."""
        ag, bg, cg, dg = self.plant
        ak, bk, ck, dk = (np.asarray(m, dtype=float) for m in (k.A, k.B, k.C, k.D))
        if self.max_pole is not None and ak.size and np.max(np.abs(np.linalg.eigvals(ak))) > self.max_pole:
            return False
        e = 1.0 / (1.0 + float(dg[0, 0] * dk[0, 0]))
        a = np.block([[ag - e * bg @ dk @ cg, e * bg @ ck], [-e * bk @ cg, ak - e * bk @ dg @ ck]])
        return bool(a.size == 0 or np.max(np.linalg.eigvals(a).real) < 0.0)

    def __call__(self, k: control.StateSpace) -> float:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            if not self.stable(k):
                return math.inf
            c = _response(k, self.omega)
            s = 1.0 / (1.0 + self.g * c)
            maps = {"w1_s": s, "w2_cs": c * s, "w3_t": self.g * c * s}
            total = sum(np.abs(self.w[name] * maps[name]) ** 2 for name in self.w)
            value = float(np.sqrt(np.max(total)))
        return value if math.isfinite(value) else math.inf


def _response(k: control.StateSpace, omega: np.ndarray) -> np.ndarray:
    a, b, c, d = (np.asarray(m, dtype=float) for m in (k.A, k.B, k.C, k.D))
    if not a.size:
        return np.full(omega.size, d[0, 0], dtype=complex)
    lam, vecs = np.linalg.eig(a)
    left = (c @ vecs).ravel()
    right = np.linalg.solve(vecs, b).ravel()
    return d[0, 0] + np.sum((left * right)[None, :] / (1j * omega[:, None] - lam[None, :]), axis=1)


def refine_fixed_order(objective: GridObjective, controller) -> control.StateSpace | None:
    """Descend J at the order of ``controller`` from it (module docstring).

    Parameters
    ----------
    objective : GridObjective
        The grid objective (its problem, frequencies and pole bound).
    controller : control.StateSpace
        The start, stabilising.

    Returns
    -------
    control.StateSpace or None
        The refined controller (same order), or None when the start has no well-conditioned
        modal form or the descent does not improve the grid objective.
    """
    controller = control.ss(controller)
    start = _modal_start(controller, objective.problem.omega0)
    if start is None:
        return None
    modal, x0, logs = start
    # the search runs on x / scale for the residues and D (each starts at +-1) and on the logarithms as they are
    linear = np.abs(x0[~logs])
    floor = max(float(np.max(linear)) if linear.size else 1.0, 1e-300) * 1e-6
    scale = np.where(logs, 1.0, np.maximum(np.abs(x0), floor))

    def of_parameters(theta):
        if not np.all(np.isfinite(theta)) or np.max(np.abs(theta[logs]), initial=0.0) > 700.0:
            return math.inf
        return objective(_state_space(modal, theta * scale))

    theta0 = x0 / scale
    j0 = of_parameters(theta0)
    if not math.isfinite(j0):
        return None
    theta, value = theta0, j0
    for _ in range(_RESTARTS):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            found = scipy.optimize.minimize(of_parameters, theta, method="Nelder-Mead",
                                            options={"adaptive": True, "xatol": 1e-9, "fatol": _FATOL_REL * value,
                                                     "maxfev": _EVALUATIONS_PER_PARAMETER * max(x0.size, 2)})
        if not found.fun < value:
            break
        improvement = 1.0 - float(found.fun) / value
        theta, value = found.x, float(found.fun)
        if improvement < _RESTART_RTOL:
            break
    if not value < j0:
        return None
    return _state_space(modal, theta * scale)
