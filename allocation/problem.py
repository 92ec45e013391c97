"""The allocation problem, its validation, and the result every solver returns.

Problem: forces ``f`` in R^m produce joint torques ``tau = J^T f``
in R^n (Eq. 6). In lexicographic order:

1. box limits ``fmin <= f <= fmax`` (tightened by rate limits) are hard;
2. the preload ``d^T f >= F`` (or ``= F``) along a unit ``d`` in ``null(J^T)``
   is hard, unless no force in the box meets it: then ``F`` is relaxed to the
   nearest value the box allows and the result reports it;
3. the weighted torque error ``|| diag(priority) (J^T f - tau) ||_2`` is least;
4. the chosen norm of ``f`` (2: ``f^T W f``; inf: ``max w_i |f_i|``;
   1: ``sum w_i |f_i|``) is least;
5. ties of the infinity- and 1-norm go to the least 2-norm ``||f||_2``.

Shapes and the batch axis: one problem is ``J`` of shape ``(m,)`` (one joint)
or ``(m, n)`` with ``tau`` of shape ``()`` or ``(n,)``; a batch of ``N`` problems
is ``J`` of shape ``(N, m)`` (one joint each) or ``(N, m, n)`` with ``tau`` of
shape ``(N,)`` or ``(N, n)``. A 2-D ``J`` with a 1-D ``tau`` reads both ways when
``J`` is square and ``tau`` has its length (``(2, 2)`` with ``(2,)`` is one
two-joint problem or two one-joint problems), so the keyword ``batch`` says
which: ``batch=True`` makes the first axis the batch, ``batch=False`` makes
``J`` a single problem. Left ``None``, the batch axis is inferred from shapes
that admit one reading only, and the ambiguous shapes are refused with an
:class:`~hinfdesign.errors.InvalidArgumentError`; code whose batch size varies
(trajectories, Monte Carlo chunks) should always pass ``batch``. A single zero
entry ``j_i`` is legitimate (the paper's ``j1 = 0`` at ``gamma = 0``), and entries
of round-off size next to the largest of their sample are made exactly zero
(:func:`allocation.scaling.zero_roundoff_arms`); a sample whose ``J^T`` is rank
deficient (for ``n = 1``, a zero ``J``) is rejected, and so is complex input
(its imaginary part would be dropped).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_choice, require_finite_array, require_positive

from allocation.scaling import row_max_abs, zero_roundoff_arms

__all__ = ["NORMS", "Preload", "AllocationProblem", "AllocationResult", "build_problem", "reachable_preload"]

NORMS = ("2", "inf", "1")

# A sample is rank deficient when sigma_min(J) <= RANK_TOL sigma_max(J).
RANK_TOL = 1e-12
# The null-space direction given by the user must satisfy |J^T d| <= this * ||J||.
NULLSPACE_TOL = 1e-9


@dataclass(frozen=True)
class Preload:
    """An internal force along ``direction`` (unit, in ``null(J^T)``): ``d^T f >= force``, or ``=`` if ``exact``.

    ``direction=None`` means Eq. 10's ``n`` for ``m = 2`` and, for ``m = n + 1``,
    the generalised cross product (:func:`allocation.closed_forms.nullspace_direction`);
    it is required when ``m > n + 1``.
    """

    force: object
    exact: bool = False
    direction: object = None


@dataclass(frozen=True)
class AllocationProblem:
    """A validated, batched problem: ``J (N, m, n)``, ``tau (N, n)``, bounds ``(N, m)`` (+-inf when absent)."""

    J: np.ndarray
    tau: np.ndarray
    norm: str
    fmin: np.ndarray
    fmax: np.ndarray
    weights: np.ndarray | None          # (m,) diagonal or (m, m) SPD (norm "2" only)
    priority: np.ndarray | None         # (n,)
    preload_force: np.ndarray | None    # (N,)
    preload_direction: np.ndarray | None  # (N, m), unit, in null(J^T)
    preload_exact: bool
    batched: bool
    tau_shape: tuple
    force_shape: tuple

    @property
    def size(self) -> int:
        return self.J.shape[0]

    @property
    def m(self) -> int:
        return self.J.shape[1]

    @property
    def n(self) -> int:
        return self.J.shape[2]

    @property
    def has_limits(self) -> bool:
        return bool(np.any(np.isfinite(self.fmin)) or np.any(np.isfinite(self.fmax)))

    @property
    def has_preload(self) -> bool:
        return self.preload_force is not None

    def subset(self, mask: np.ndarray) -> "AllocationProblem":
        """The samples where ``mask`` is true, as a batched problem.

        Parameters
        ----------
        mask : numpy.ndarray, shape (N,)
            Boolean selection of samples.

        Returns
        -------
        AllocationProblem
        """
        pick = (lambda a: None if a is None else a[mask])
        return AllocationProblem(J=self.J[mask], tau=self.tau[mask], norm=self.norm, fmin=self.fmin[mask],
                                 fmax=self.fmax[mask], weights=self.weights, priority=self.priority,
                                 preload_force=pick(self.preload_force),
                                 preload_direction=pick(self.preload_direction),
                                 preload_exact=self.preload_exact, batched=True,
                                 tau_shape=(int(mask.sum()), self.n), force_shape=(int(mask.sum()), self.m))


@dataclass(frozen=True)
class AllocationResult:
    """Forces and what they achieve; every field is batched when the problem is.

    ``torque`` is ``J^T f`` achieved, ``torque_error = torque - tau``;
    ``saturated`` is true where the torque or the preload could not be met
    within the limits; ``active`` is -1 / +1 where a force sits on its lower /
    upper limit, else 0; ``preload`` is ``d^T f`` (``None`` without preload);
    ``method`` names the solver(s) that answered.
    """

    forces: np.ndarray
    torque: np.ndarray
    torque_error: np.ndarray
    saturated: np.ndarray | bool
    active: np.ndarray
    method: str
    norm: str
    preload: np.ndarray | float | None = None
    preload_met: np.ndarray | bool | None = None
    status: str = "optimal"
    extra: dict = field(default_factory=dict, compare=False, repr=False)

    def to_dict(self) -> dict:
        """The result as a JSON-ready dict (arrays as lists).

        Returns
        -------
        dict
        """
        out = {"forces": self.forces, "torque": self.torque, "torque_error": self.torque_error,
               "saturated": self.saturated, "active": self.active, "method": self.method, "norm": self.norm,
               "status": self.status}
        if self.preload is not None:
            out["preload"], out["preload_met"] = self.preload, self.preload_met
        return out

    def __str__(self) -> str:
        sat = np.asarray(self.saturated)
        if sat.ndim == 0:
            head = f"forces {np.array2string(np.asarray(self.forces), precision=6)} N"
            tail = f"torque {np.array2string(np.asarray(self.torque), precision=6)}, "
            tail += f"error {np.array2string(np.asarray(self.torque_error), precision=3)}"
            tail += ", saturated" if bool(sat) else ""
        else:
            head = f"{sat.size} allocations"
            tail = f"{int(sat.sum())} saturated, worst |torque error| {np.max(np.abs(self.torque_error), initial=0):.3g}"
        return f"AllocationResult({self.norm}-norm by {self.method}: {head}; {tail})"


def build_problem(J, tau, *, batch=None, norm="2", fmin=None, fmax=None, preload=None, weights=None,
                  priority=None, previous=None, rate_limit=None, dt=None) -> AllocationProblem:
    """Validate the arguments of :func:`allocation.allocate` into an :class:`AllocationProblem`.

    ``batch`` (``True``, ``False`` or ``None``) says whether the first axis of
    ``J`` and ``tau`` is a batch axis; ``None`` infers it where the shapes admit
    one reading only (module docstring, "Shapes and the batch axis").

    Parameters
    ----------
    J, tau, batch, norm, fmin, fmax, preload, weights, priority, previous, rate_limit, dt
        As :func:`allocation.allocate`.

    Returns
    -------
    AllocationProblem
        Batched arrays (N samples), the box tightened by the rate limits.

    Raises
    ------
    InvalidArgumentError
        Naming the first invalid argument, its value and the allowed range.
    """
    norm = require_choice("norm", str(norm), NORMS)
    if batch is not None and not isinstance(batch, (bool, np.bool_)):
        raise InvalidArgumentError("batch", batch, "True (first axis is the batch), False (one problem) or None")
    _require_real(J=J, tau=tau, fmin=fmin, fmax=fmax, weights=weights, priority=priority, previous=previous,
                  rate_limit=rate_limit, preload=preload.force if isinstance(preload, Preload) else preload)
    j = require_finite_array("J", J, ndim=(1, 2, 3))
    t = require_finite_array("tau", tau, ndim=(0, 1, 2))
    j3, t2, batched = _shapes(j, t, J, tau, None if batch is None else bool(batch))
    size, m, n = j3.shape
    if m < n:
        raise InvalidArgumentError("J", J, f"at least as many actuators as joints (m >= n), got m={m}, n={n}")
    j3, j_max = zero_roundoff_arms(j3)
    _check_rank(j3, J, j_max)
    force_shape = (size, m) if batched else (m,)

    lo = _bound("fmin", fmin, size, m, -np.inf)
    hi = _bound("fmax", fmax, size, m, np.inf)
    if np.any(lo > hi):
        raise InvalidArgumentError("fmin", fmin, "<= fmax for every actuator")
    if rate_limit is not None or previous is not None or dt is not None:
        lo, hi = _rate_box(lo, hi, previous, rate_limit, dt, size, m)

    w = _weights(weights, norm, m)
    p = None
    if priority is not None:
        p = require_finite_array("priority", priority, ndim=(0, 1))
        p = np.broadcast_to(p, (n,)).astype(float) if p.ndim == 0 or p.shape == (n,) else None
        if p is None or np.any(p <= 0):
            raise InvalidArgumentError("priority", priority, f"{n} positive numbers (one per torque axis)")

    force, direction, exact = _preload(preload, j3, size, m, n)
    return AllocationProblem(J=j3, tau=t2, norm=norm, fmin=lo, fmax=hi, weights=w, priority=p,
                             preload_force=force, preload_direction=direction, preload_exact=exact,
                             batched=batched, tau_shape=t.shape, force_shape=force_shape)


def _require_real(**values) -> None:
    """Refuse complex input: converting it to float would drop the imaginary part silently."""
    for name, value in values.items():
        if value is not None and _has_complex(value):
            raise InvalidArgumentError(name, value, "real numbers (a complex value has no meaning as a force, "
                                                    "torque or moment arm)")


def _has_complex(value) -> bool:
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return False
    return bool(np.iscomplexobj(arr) or (arr.dtype == object and any(isinstance(v, complex) for v in arr.ravel())))


def _shapes(j, t, J, tau, batch):
    """``(J (N, m, n), tau (N, n), batched)`` for the shapes of the module docstring."""
    if batch is None:
        batch = _infer_batch(j, t, J, tau)
    if not batch:
        if j.ndim == 1 and t.shape in ((), (1,)):
            return j[None, :, None], t.reshape(1, 1), False       # (m,), tau () or (1,)
        if j.ndim == 2 and t.shape == (j.shape[1],):
            return j[None], t[None], False                        # (m, n), tau (n,)
        if j.ndim == 2 and t.ndim == 0 and j.shape[1] == 1:
            return j[None], t.reshape(1, 1), False                # (m, 1), tau ()
        raise InvalidArgumentError("tau", tau, f"shape () for J of shape (m,), or (n,) for J of shape (m, n), "
                                               f"with batch=False; got tau {t.shape} for J {j.shape}")
    if j.ndim == 2 and t.shape == (j.shape[0],):
        return j[:, :, None], t[:, None], True                    # (N, m), tau (N,)
    if j.ndim == 3 and t.shape == (j.shape[0], j.shape[2]):
        return j, t, True                                         # (N, m, n), tau (N, n)
    if j.ndim == 3 and j.shape[2] == 1 and t.shape == (j.shape[0],):
        return j, t[:, None], True                                # (N, m, 1), tau (N,)
    raise InvalidArgumentError("tau", tau, f"shape (N,) for J of shape (N, m), or (N, n) for J of shape "
                                           f"(N, m, n), with batch=True; got tau {t.shape} for J {j.shape}")


def _infer_batch(j, t, J, tau) -> bool:
    """The batch axis of shapes that admit one reading; ambiguous shapes are refused."""
    if j.ndim != 2:
        return j.ndim == 3
    single = t.shape == (j.shape[1],) or (t.ndim == 0 and j.shape[1] == 1)
    several = t.shape == (j.shape[0],)
    if single and several:
        raise InvalidArgumentError("batch", None, f"True or False: J of shape {j.shape} with tau of shape "
                                                  f"{t.shape} is either one problem with {j.shape[1]} torques "
                                                  f"or {j.shape[0]} problems with one torque each")
    return several


def _check_rank(j3: np.ndarray, J, big: np.ndarray) -> None:
    if j3.shape[2] == 1:
        bad = big == 0.0
    else:  # singular values of J / max|J|: no overflow or underflow at any scale
        sv = np.linalg.svd(j3 / np.where(big > 0, big, 1.0)[:, None, None], compute_uv=False)
        bad = sv[:, -1] <= RANK_TOL * sv[:, 0]
    if np.any(bad):
        k = int(np.argmax(bad))
        raise InvalidArgumentError("J", J, f"a Jacobian whose transpose has full row rank; sample {k} is rank "
                                           "deficient (a zero J for one joint)")


def _bound(name, value, size, m, default):
    if value is None:
        return np.full((size, m), default)
    arr = np.asarray(value, dtype=float) if not isinstance(value, str) else None
    if arr is None or np.any(np.isnan(arr)):
        raise InvalidArgumentError(name, value, "numbers (inf allowed, NaN not)")
    if np.any(arr == -default):
        raise InvalidArgumentError(name, value, f"finite or {default} (not {-default})")
    try:
        return np.array(np.broadcast_to(arr, (size, m)), dtype=float)
    except ValueError:
        raise InvalidArgumentError(name, value, f"a scalar, ({m},) or ({size}, {m}) array") from None


def _rate_box(lo, hi, previous, rate_limit, dt, size, m):
    if previous is None or rate_limit is None or dt is None:
        raise InvalidArgumentError("rate_limit", rate_limit, "given together with previous and dt")
    step = require_positive("dt", dt)
    prev = require_finite_array("previous", previous, ndim=(1, 2))
    rate = np.asarray(rate_limit, dtype=float)
    if np.any(np.isnan(rate)) or np.any(rate <= 0):
        raise InvalidArgumentError("rate_limit", rate_limit, "positive numbers (N/s)")
    try:
        prev = np.broadcast_to(prev, (size, m))
        rate = np.broadcast_to(rate, (size, m))
    except ValueError:
        raise InvalidArgumentError("previous", previous, f"forces of shape ({m},) or ({size}, {m})") from None
    lo2, hi2 = np.maximum(lo, prev - rate * step), np.minimum(hi, prev + rate * step)
    if np.any(lo2 > hi2):
        raise InvalidArgumentError("previous", previous, "within rate_limit * dt of [fmin, fmax]")
    return lo2, hi2


def _weights(weights, norm, m):
    if weights is None:
        return None
    w = require_finite_array("weights", weights, ndim=(1, 2))
    if w.ndim == 1:
        if w.shape != (m,) or np.any(w <= 0):
            raise InvalidArgumentError("weights", weights, f"{m} positive numbers")
        return w
    if norm != "2":
        raise InvalidArgumentError("weights", weights, f"a vector of {m} positive numbers for the {norm}-norm")
    if w.shape != (m, m) or not np.allclose(w, w.T, rtol=1e-12, atol=0) or np.any(np.linalg.eigvalsh(w) <= 0):
        raise InvalidArgumentError("weights", weights, f"a symmetric positive definite {m} x {m} matrix")
    return 0.5 * (w + w.T)


def _preload(preload, j3, size, m, n):
    if preload is None:
        return None, None, False
    spec = preload if isinstance(preload, Preload) else Preload(force=preload)
    force = require_finite_array("preload", spec.force, ndim=(0, 1))
    try:
        force = np.array(np.broadcast_to(force, (size,)), dtype=float)
    except ValueError:
        raise InvalidArgumentError("preload", spec.force, f"a scalar or {size} forces") from None
    if spec.direction is None:
        if m != n + 1:
            raise InvalidArgumentError("preload", preload, "a Preload with a direction when m > n + 1 "
                                                           "(the nullspace of J^T has dimension m - n)")
        from allocation.closed_forms import nullspace_direction
        unit = j3 / row_max_abs(j3)[:, None, None]                   # the same direction, at any scale
        return force, nullspace_direction(unit), bool(spec.exact)
    d = require_finite_array("preload.direction", spec.direction, ndim=(1, 2))
    try:
        d = np.array(np.broadcast_to(d, (size, m)), dtype=float)
    except ValueError:
        raise InvalidArgumentError("preload.direction", spec.direction, f"shape ({m},) or ({size}, {m})") from None
    length = np.linalg.norm(d, axis=1)
    if np.any(length == 0):
        raise InvalidArgumentError("preload.direction", spec.direction, "a non-zero vector")
    d = d / length[:, None]
    unit = j3 / row_max_abs(j3)[:, None, None]                       # |J^T d| <= tol ||J||, at any scale
    leak = np.linalg.norm(np.einsum("kij,ki->kj", unit, d), axis=1)
    if np.any(leak > NULLSPACE_TOL * np.linalg.norm(unit, axis=(1, 2))):
        raise InvalidArgumentError("preload.direction", spec.direction, "a vector in the nullspace of J^T")
    return force, d, bool(spec.exact)


def reachable_preload(problem: AllocationProblem) -> np.ndarray | None:
    """The preload to enforce: ``F`` itself, or the nearest value some force in the box attains.

    ``max d^T f`` over the box is separable: ``sum_i max(d_i fmin_i, d_i fmax_i)``
    (and ``min`` likewise), so no solver is needed.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem.

    Returns
    -------
    numpy.ndarray or None
        ``(N,)`` preload forces, None without a preload.
    """
    if problem.preload_force is None:
        return None
    d = problem.preload_direction
    with np.errstate(invalid="ignore"):
        up = np.where(d > 0, d * problem.fmax, np.where(d < 0, d * problem.fmin, 0.0)).sum(axis=1)
        down = np.where(d > 0, d * problem.fmin, np.where(d < 0, d * problem.fmax, 0.0)).sum(axis=1)
    if problem.preload_exact:
        return np.clip(problem.preload_force, down, up)
    return np.minimum(problem.preload_force, up)
