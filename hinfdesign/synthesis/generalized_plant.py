r"""The generalized plant of the SISO mixed-sensitivity problem, and the loop shift that removes D22.

References: Zhou, Doyle and Glover, *Robust and Optimal Control* (1996),
Sec. 14.1 (the generalized plant) and Sec. 17.2 (removing D22 by a loop
shift); Safonov, Limebeer and Chiang, "Simplifying the H-infinity theory via
loop-shifting, matrix-pencil and descriptor concepts", Int. J. Control 50
(1989) 2467-2488.

Output disturbance w = d, plant output o = d + G u, measurement y = -o,
control u = K y (so K is the negative-feedback controller C of the problem):

    z1 = W1 o,   z2 = W2 u,   z3 = W3 G u,   y = -(d + G u).

With G = (A_g, B_g, C_g, D_g) every block that G drives (W1, W3 and y) sees
D_g u, so a biproper plant gives D12 entries D_w1 D_g, D_w3 D_g, input
matrices B_w D_g into those weights' states, and D22 = -D_g.

Loop shift (ZDG Sec. 17.2): with y~ = y - D22 u the plant P~ has the same
matrices but D22 = 0. A controller u = K0 y~ of P~ is u = K y of P with

    K = K0 (I + D22 K0)^-1
      = (A0 - B0 D22 R C0,  B0 (I - D22 R D0),  R C0,  R D0),   R = (I + D0 D22)^-1,

and the two closed loops are the same system, so stability and the norm
carry over exactly; K exists iff I + D0 D22 is invertible.

Everything is in a scaled frequency x = s/omega0 (the problem's omega0 unless
another is given) with the plant gain removed, G(omega0 x) = gain0 n(x)/d(x),
d monic, as in :mod:`hinfdesign.numerics.coprime` but without its Bezout
solve (the generalized plant needs only n, d and gain0). The weights' (and, on
request, the plant's) imaginary-axis poles, modes no controller can
stabilise, are moved to -epsilon (scaled), as the LMI and Riccati methods
require; their controllers are certified on the exact problem.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import control
import numpy as np
import scipy.linalg

from hinfdesign.errors import InvalidArgumentError, SolverError
from hinfdesign.numerics.coprime import realize_common_denominator, split_imaginary_axis_factor
from hinfdesign.numerics.polynomials import scale_polynomial, tf_coefficients, trim
from hinfdesign.numerics.reduction import balanced_realization
from hinfdesign.synthesis.problem import OBJECTIVES, MixedSensitivityProblem
from hinfdesign.validation import require_positive

__all__ = ["GeneralizedPlant", "StateSpaceMatrices", "generalized_plant", "undo_loop_shift"]

# |1 + D0 D22| below this makes the shifted controller's recovery ill-posed (relative to 1 + |D0 D22|).
_WELL_POSED_RTOL = 1e-10


@dataclass(frozen=True)
class StateSpaceMatrices:
    """A controller (A, B, C, D) as plain arrays, in the generalized plant's scaled units."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray


@dataclass(frozen=True)
class GeneralizedPlant:
    """P = (A, B1, B2, C1, C2, D11, D12, D21, D22) in scaled frequency (x = s/omega0).

    ``outputs`` names the rows of z; ``epsilon`` is the shift applied (scaled units); ``blocks``
    gives each weight's states as (name, first, stop) indices of the state vector (the plant's
    states come first).
    """

    a: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    d11: np.ndarray
    d12: np.ndarray
    d21: np.ndarray
    d22: np.ndarray
    outputs: tuple
    epsilon: float
    omega0: float
    gain0: float
    blocks: tuple = ()

    @property
    def biproper(self) -> bool:
        """Whether D22 != 0 (the plant has a direct feedthrough)."""
        return bool(np.any(self.d22 != 0.0))

    def loop_shifted(self) -> "GeneralizedPlant":
        """P~ with D22 = 0 (module docstring); design for it, then recover with :func:`undo_loop_shift`."""
        return replace(self, d22=np.zeros_like(self.d22))

    def state_space(self) -> control.StateSpace:
        """P as one StateSpace with inputs [w; u] and outputs [z; y] (for control.hinfsyn)."""
        b = np.hstack([self.b1, self.b2])
        c = np.vstack([self.c1, self.c2])
        d = np.block([[self.d11, self.d12], [self.d21, self.d22]])
        return control.ss(self.a, b, c, d)


def undo_loop_shift(controller: StateSpaceMatrices, d22: np.ndarray) -> StateSpaceMatrices:
    """K = K0 (I + D22 K0)^-1 from a controller K0 of the loop-shifted plant (module docstring).

    Raises
    ------
    SolverError
        If I + D0 D22 is singular (the recovered loop would be ill-posed).
    """
    d22 = np.atleast_2d(np.asarray(d22, dtype=float))
    if not np.any(d22):
        return controller
    a0, b0, c0, d0 = controller.a, controller.b, controller.c, controller.d
    well_posed = np.eye(d0.shape[0]) + d0 @ d22
    if abs(np.linalg.det(well_posed)) <= _WELL_POSED_RTOL * (1.0 + float(np.max(np.abs(d0 @ d22)))):
        raise SolverError("the loop-shifted controller makes 1 + D_K D22 singular (an ill-posed loop); "
                          "change epsilon", solver="loop shift", status="ill-posed")
    r = np.linalg.inv(well_posed)
    return StateSpaceMatrices(a=a0 - b0 @ d22 @ r @ c0, b=b0 @ (np.eye(d22.shape[0]) - d22 @ r @ d0),
                              c=r @ c0, d=r @ d0)


def _weight_realization(wn, wd, *, balanced: bool):
    """(A, B, C, D) of one weight: controllable canonical form, or balanced (Moore 1981) when asked and stable."""
    aw, bw, cw, dw = realize_common_denominator([wn], wd)
    if not balanced or aw.shape[0] == 0 or np.max(np.linalg.eigvals(aw).real) >= 0:
        return aw, bw, cw, dw
    system = balanced_realization(control.ss(aw, bw, cw, dw))
    if system.nstates != aw.shape[0]:
        return aw, bw, cw, dw
    return tuple(np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))


def _shift_axis_poles(num, den, epsilon: float):
    axis, rest, roots = split_imaginary_axis_factor(den)
    if axis.size == 1:
        return num, den
    shifted = np.real(np.poly(roots - epsilon))
    return num, np.polymul(rest, shifted)


@dataclass(frozen=True)
class _ScaledPlant:
    """G(omega0 x) = gain0 n(x)/d(x) with d monic and max |n| = 1 (the normalisation of the coprime factors)."""

    n: np.ndarray
    d: np.ndarray
    omega0: float
    gain0: float


def _scaled_plant(problem: MixedSensitivityProblem, omega0: float) -> _ScaledPlant:
    num, den = tf_coefficients(problem.plant)
    num_s, den_s = scale_polynomial(num, omega0), scale_polynomial(den, omega0)
    num_s, den_s = num_s / den_s[0], den_s / den_s[0]
    gain0 = float(np.max(np.abs(num_s)))
    return _ScaledPlant(n=trim(num_s / gain0), d=den_s, omega0=omega0, gain0=gain0)


def generalized_plant(problem: MixedSensitivityProblem, *, epsilon: float, shift_plant: bool = False,
                      rho: float = 0.0, omega0: float | None = None,
                      balanced_weights: bool = False, balanced_plant: bool = False) -> GeneralizedPlant:
    """Build the scaled generalized plant of the module docstring (D22 = -D_g, nonzero for a biproper plant).

    Parameters
    ----------
    epsilon : float
        Imaginary-axis poles of the weights are moved to -epsilon (relative to omega0).
    shift_plant : bool
        Also move the plant's imaginary-axis poles (the Riccati method needs it).
    rho : float
        If > 0, append z = rho u (scaled) so that D12 has full column rank (Riccati method).
    omega0 : float, optional
        Frequency scale (rad/s) of x = s/omega0; the problem's by default.
    balanced_weights : bool
        Realise each weight without imaginary-axis poles in balanced coordinates instead of
        the controllable canonical form (a W1 pole at 1e-3 rad/s gives companion entries
        spanning 1e-6 to 1); a weight whose poles were shifted by epsilon keeps the canonical
        form (measured with the LMI on the paper's problem: 7.3e-4 above gamma* against
        4.0e-3 balanced).
    balanced_plant : bool
        Realise the plant in its controllable canonical form diagonally balanced
        (:func:`scipy.linalg.matrix_balance`, powers of two, so exact): the companion form of a
        plant with modes at 40 and 120 rad/s on omega0 = 1 has entries from 1 to 2e7, and the
        Riccati equations of SB10AD lose their accuracy on it.

    Raises
    ------
    InvalidArgumentError
        For a non-positive epsilon or a weight with right-half-plane poles.
    """
    epsilon = require_positive("epsilon", epsilon)
    omega0 = problem.omega0 if omega0 is None else require_positive("omega0", omega0)
    fact = _scaled_plant(problem, omega0)
    n, d = fact.n, fact.d
    if shift_plant:
        n, d = _shift_axis_poles(n, d, epsilon)
    ag, bg, cg, dg = realize_common_denominator([n], d)
    if balanced_plant and ag.size:
        ag, (scaling, _) = scipy.linalg.matrix_balance(ag, permute=False, separate=True)
        bg, cg = bg / scaling[:, None], cg * scaling[None, :]
    d_g = float(dg[0, 0])
    weights = replace(problem, omega0=omega0).scaled_weights(fact)
    blocks = []
    for name in OBJECTIVES:
        if name in weights:
            wn, wd = _shift_axis_poles(*weights[name], epsilon)
            shifted = wd is not weights[name][1]
            if wd.size > 1 and np.any(np.roots(wd).real > 0):
                raise InvalidArgumentError(name[:2], "unstable poles", "a weight with no right-half-plane poles")
            blocks.append((name, _weight_realization(wn, wd, balanced=balanced_weights and not shifted)))
    ng = ag.shape[0]
    sizes = [blk[1][0].shape[0] for blk in blocks]
    n_total = ng + sum(sizes)
    a = np.zeros((n_total, n_total))
    a[:ng, :ng] = ag
    b1 = np.zeros((n_total, 1))
    b2 = np.zeros((n_total, 1))
    b2[:ng] = bg
    rows_c1, rows_d11, rows_d12, outputs, spans = [], [], [], [], []
    offset = ng
    for (name, (aw, bw, cw, dw)), size in zip(blocks, sizes):
        sl = slice(offset, offset + size)
        spans.append((name, offset, offset + size))
        a[sl, sl] = aw
        c1 = np.zeros(n_total)
        c1[sl] = cw[0]
        dw = float(dw[0, 0])
        if name == "w2_cs":  # driven by u
            b2[sl] = bw
            rows_d11.append(0.0)
            rows_d12.append(dw)
        else:  # driven by o = G u + d (W1) or G u (W3)
            a[sl, :ng] = bw @ cg
            b2[sl] = bw * d_g
            c1[:ng] = dw * cg[0]
            if name == "w1_s":
                b1[sl] = bw
            rows_d11.append(dw if name == "w1_s" else 0.0)
            rows_d12.append(dw * d_g)
        rows_c1.append(c1)
        outputs.append(name)
        offset += size
    if rho > 0:
        rows_c1.append(np.zeros(n_total))
        rows_d11.append(0.0)
        rows_d12.append(float(rho))
        outputs.append("rho_u")
    c2 = -np.concatenate([cg[0], np.zeros(n_total - ng)])[None, :]
    return GeneralizedPlant(a=a, b1=b1, b2=b2, c1=np.array(rows_c1), c2=c2, d11=np.array(rows_d11)[:, None],
                            d12=np.array(rows_d12)[:, None], d21=np.array([[-1.0]]), d22=np.array([[-d_g if d_g else 0.0]]),
                            outputs=tuple(outputs), epsilon=epsilon, omega0=fact.omega0, gain0=fact.gain0,
                            blocks=tuple(spans))
