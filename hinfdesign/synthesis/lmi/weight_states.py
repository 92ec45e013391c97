r"""Weight states the controller can reconstruct exactly, measured in the LMI's generalized plant.

References: Sefton and Glover, "Pole/zero cancellations in the general
H-infinity problem with reference to a two block design", Systems & Control
Letters 14 (1990) 295-306 (the optimal S/KS controller has the stable poles of
W1 as its own poles, cancelled in the closed loop); Zhou, Doyle and Glover
(1996), Sec. 16.8 (output feedback with extra measurements).

W1 is driven by o = d + G u = -y, the negated measurement, so its state obeys
x_w' = A_w x_w - B_w y: a filter of y that any controller can run. A state
block whose equation involves only the block itself, y and u,

    x_w' = A_ww x_w + L_y y + L_u u,

is *reconstructible*. Measuring it, y_a = [y; x_w] (C2 gains identity rows on
the block, D21 and D22 zero rows), does not change the optimum: a controller
K_a(y, x_w) of the augmented plant gives the controller

    x_f' = A_ww x_f + L_y y + L_u u,   u = K_a(y, x_f)

of the original one, with x_f - x_w obeying e' = A_ww e, e(0) = 0, so both
closed loops have the same T_zw; conversely every controller of the original
plant is one of the augmented plant that ignores x_w. In realisation form,
with K_a = (A_k, [B_y, B_x], C_k, [D_y, D_x]):

    K = ([[A_k, B_x], [L_u C_k, A_ww + L_u D_x]],  [[B_y], [L_y + L_u D_y]],  [C_k, D_x],  D_y).

Why: the optimal controller of the original plant copies the W1 poles, so its
closed loop has modes at those poles that are (nearly) uncontrollable and
unobservable. For a slow W1 pole (|W1(0)| = 1e8 at 1e-3 rad/s) the closed-loop
Lyapunov matrix of the bounded-real LMI then spans more than an interior point
at 1e-9 resolves. With the block measured, the copy is part of the recovered
controller, not of the LMI's unknowns.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hinfdesign.synthesis.generalized_plant import GeneralizedPlant, StateSpaceMatrices

__all__ = ["WeightFilter", "measure_weight_states"]

# A block is reconstructible if its equation is matched by y and u to this relative accuracy.
_MATCH_RTOL = 1e-10


@dataclass(frozen=True)
class WeightFilter:
    """x_f' = A x_f + L_y y + L_u u, the copy of measured weight states the controller runs (module docstring)."""

    a: np.ndarray
    l_y: np.ndarray
    l_u: np.ndarray

    def close(self, controller: StateSpaceMatrices) -> StateSpaceMatrices:
        """The controller of the original plant from one of the augmented plant (inputs [y; x_w])."""
        ny = self.l_y.shape[1]
        ak, ck = controller.a, controller.c
        by, bx = controller.b[:, :ny], controller.b[:, ny:]
        dy, dx = controller.d[:, :ny], controller.d[:, ny:]
        a = np.block([[ak, bx], [self.l_u @ ck, self.a + self.l_u @ dx]])
        b = np.vstack([by, self.l_y + self.l_u @ dy])
        return StateSpaceMatrices(a=a, b=b, c=np.hstack([ck, dx]), d=dy)


def measure_weight_states(plant: GeneralizedPlant, names=("w1_s",)):
    """The plant with the reconstructible states of the named weights measured, and their filter.

    Returns
    -------
    tuple
        (augmented plant, :class:`WeightFilter`), or (``plant``, None) if no named block is
        reconstructible (module docstring).
    """
    n, nu = plant.a.shape[0], plant.b2.shape[1]
    chosen = [np.arange(first, stop) for name, first, stop in plant.blocks if name in names and stop > first]
    chosen = [idx for idx in chosen if _filter_gains(plant, idx) is not None]
    if not chosen:
        return plant, None
    idx = np.concatenate(chosen)
    l_y, l_u = _filter_gains(plant, idx)
    rows = np.zeros((idx.size, n))
    rows[np.arange(idx.size), idx] = 1.0
    augmented = replace(plant, c2=np.vstack([plant.c2, rows]),
                        d21=np.vstack([plant.d21, np.zeros((idx.size, plant.d21.shape[1]))]),
                        d22=np.vstack([plant.d22, np.zeros((idx.size, nu))]))
    return augmented, WeightFilter(a=plant.a[np.ix_(idx, idx)], l_y=l_y, l_u=l_u)


def _filter_gains(plant: GeneralizedPlant, idx: np.ndarray):
    """(L_y, L_u) with [A_wo, B1_w, B2_w] = L_y [C2_o, D21, D22] + L_u [0, 0, I], or None (no exact match).

    ``o`` are the states outside the block; the measurement must not see the block (C2_w = 0).
    """
    n = plant.a.shape[0]
    others = np.setdiff1d(np.arange(n), idx)
    if np.any(plant.c2[:, idx]):
        return None
    nu = plant.b2.shape[1]
    target = np.hstack([plant.a[np.ix_(idx, others)], plant.b1[idx], plant.b2[idx]])
    basis = np.vstack([np.hstack([plant.c2[:, others], plant.d21, plant.d22]),
                       np.hstack([np.zeros((nu, others.size + plant.d21.shape[1])), np.eye(nu)])])
    gains, *_ = np.linalg.lstsq(basis.T, target.T, rcond=None)
    gains = gains.T
    if np.max(np.abs(gains @ basis - target), initial=0.0) > _MATCH_RTOL * max(np.max(np.abs(target)), 1.0):
        return None
    ny = plant.c2.shape[0]
    return gains[:, :ny], gains[:, ny:]
