r"""The linear tracking error along a sampled reference, over a set of inertias, with the best feedforward.

On the design model (:mod:`hinfdesign.specs.design_model`) the error of the loop
tau = I_ff r'' + C r - C_fb y at the true inertia I_k is

    e_k = E_0,k r - I_ff E_1,k r,

affine in the feedforward inertia I_ff. The loop starts at rest at r(0), so the
response to r - r(0) from the zero state is simulated (E has the factor s^2, so a
constant offset has no error). Both parts of every inertia share the closed-loop
denominator, so they are realised as one single-input two-output system,
diagonally balanced (scipy.linalg.matrix_balance; Parlett and Reinsch 1969) because
the companion coefficients span many decades, stacked for all inertias and
simulated in one ``control.forced_response`` call (the input linearly interpolated
between samples).

The worst RMS error J(I_ff) = max_k ||e_0,k - I_ff e_1,k||_2/sqrt(N) is a maximum of
norms of affine functions of I_ff, hence convex (Boyd and Vandenberghe, *Convex
Optimization*, 2004, Sec. 3.2.3), so its minimiser over an interval is found by a
bounded scalar search without local minima: the minimax feedforward for that
feedback, exactly the "feedforward designed" degree of freedom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.signal

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.validation import require_finite_array

__all__ = ["TrackingErrors", "default_inertias", "check_reference", "tracking_errors"]

#: Number of inertias of the default sample set, spread linearly over the interval (ends included).
DEFAULT_INERTIA_COUNT = 9
# Relative spacing tolerance of a uniformly sampled reference (python-control requires equal steps).
_UNIFORM_RTOL = 1e-9
# The minimax feedforward is searched in [0, this times I_max].
_FEEDFORWARD_SPAN = 2.0


@dataclass(frozen=True)
class TrackingErrors:
    """RMS tracking errors of one feedback and feedforward at each inertia of a sample set.

    Attributes
    ----------
    inertias : tuple of float
        The true inertias simulated.
    rms : tuple of float
        RMS error (rad) along the reference at each inertia.
    feedforward_inertia : float
        I_ff used.
    """

    inertias: tuple[float, ...]
    rms: tuple[float, ...]
    feedforward_inertia: float

    @property
    def worst_rms(self) -> float:
        return max(self.rms)

    @property
    def worst_inertia(self) -> float:
        return self.inertias[int(np.argmax(self.rms))]

    def __str__(self) -> str:
        return (f"worst RMS error {1e3 * self.worst_rms:.4g} mrad at I = {self.worst_inertia:.4g} "
                f"(I_ff = {self.feedforward_inertia:.4g}, {len(self.inertias)} inertias)")


def default_inertias(model: DesignModel, count: int = DEFAULT_INERTIA_COUNT) -> tuple[float, ...]:
    """``count`` inertias spread linearly over the model's interval, both ends included.

    Parameters
    ----------
    model : DesignModel
        The model and its interval.
    count : int, optional
        How many (default 9).

    Returns
    -------
    tuple of float
    """
    return tuple(float(i) for i in np.linspace(model.inertia_min, model.inertia_max, int(count)))


def check_reference(t, r) -> tuple[np.ndarray, np.ndarray]:
    """The reference as float arrays, if ``t`` is uniformly spaced and increasing and ``r`` matches it.

    Parameters
    ----------
    t, r : array_like
        Sample times (s) and reference angles (rad), one-dimensional, the same length (>= 3).

    Returns
    -------
    t, r : numpy.ndarray

    Raises
    ------
    InvalidArgumentError
        If either is not finite and one-dimensional, the lengths differ, or ``t`` is not uniform.
    """
    t = require_finite_array("t", t, ndim=(1,))
    r = require_finite_array("r", r, ndim=(1,))
    if t.size < 3 or r.size != t.size:
        raise InvalidArgumentError("r", f"{r.size} samples", f"as many samples as t ({t.size}), at least 3")
    steps = np.diff(t)
    if not np.all(steps > 0) or np.ptp(steps) > _UNIFORM_RTOL * np.mean(steps):
        raise InvalidArgumentError("t", f"steps from {steps.min():.6g} to {steps.max():.6g} s",
                                   "uniformly spaced increasing times")
    return t, r


def _balanced(a, b, c, d):
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    return a * (1.0 / scale)[:, None] * scale[None, :], b / scale[:, None], c * scale[None, :], d


def _error_parts(model: DesignModel, feedback, t, r, inertias) -> tuple[np.ndarray, np.ndarray]:
    """e_0,k and e_1,k (rows k) along r - r(0) from rest (module docstring)."""
    real = model.realise(feedback)
    blocks = []
    for inertia in inertias:
        e0, e1, chi = model.tracking_polynomials(real, inertia=inertia)
        unit = chi[0]
        width = chi.size
        nums = np.vstack([np.pad(p, (width - p.size, 0)) for p in (e0, e1)]) / unit
        blocks.append(_balanced(*scipy.signal.tf2ss(nums, chi / unit)))
    a = scipy.linalg.block_diag(*(blk[0] for blk in blocks))
    b = np.vstack([blk[1] for blk in blocks])
    c = scipy.linalg.block_diag(*(blk[2] for blk in blocks))
    d = np.vstack([blk[3] for blk in blocks])
    out = control.forced_response(control.ss(a, b, c, d), T=t, U=r - r[0]).outputs
    return out[0::2], out[1::2]


def tracking_errors(model: DesignModel, feedback, t, r, *, inertias=None,
                    feedforward_inertia: float | None = None) -> TrackingErrors:
    """The RMS tracking error along the reference at each inertia, the feedforward given or minimax.

    Parameters
    ----------
    model : DesignModel
        The design model.
    feedback : control.TransferFunction or control.StateSpace
        The controller C (stabilising at every inertia of the set).
    t, r : array_like
        The reference, sampled uniformly (:func:`check_reference`); the loop starts at rest at r(0).
    inertias : sequence of float, optional
        The true inertias; default :func:`default_inertias`.
    feedforward_inertia : float, optional
        I_ff >= 0; default the minimax one (module docstring), which minimises the worst RMS error.

    Returns
    -------
    TrackingErrors

    Raises
    ------
    InvalidArgumentError
        For a bad reference, inertia or feedforward.
    """
    t, r = check_reference(t, r)
    inertias = default_inertias(model) if inertias is None else \
        tuple(float(i) for i in require_finite_array("inertias", inertias, ndim=(1,)))
    if not inertias or min(inertias) <= 0:
        raise InvalidArgumentError("inertias", inertias, "one or more inertias > 0")
    e0, e1 = _error_parts(model, feedback, t, r, inertias)

    def rms(i_ff: float) -> np.ndarray:
        return np.sqrt(np.mean((e0 - i_ff * e1) ** 2, axis=1))

    if feedforward_inertia is None:
        span = _FEEDFORWARD_SPAN * model.inertia_max
        result = scipy.optimize.minimize_scalar(lambda x: float(np.max(rms(x))), bounds=(0.0, span),
                                                method="bounded", options={"xatol": 1e-10 * span})
        i_ff = float(result.x)
    else:
        i_ff = float(feedforward_inertia)
        if not math.isfinite(i_ff) or i_ff < 0:
            raise InvalidArgumentError("feedforward_inertia", feedforward_inertia, "a finite number >= 0")
    return TrackingErrors(inertias=inertias, rms=tuple(float(v) for v in rms(i_ff)), feedforward_inertia=i_ff)
