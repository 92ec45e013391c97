r"""The standard assumptions of two-Riccati H-infinity synthesis, checked one by one.

Zhou, Doyle and Glover, *Robust and Optimal Control* (1996), Sections 14.1 and
16.1, for P = [A, B1, B2; C1, D11, D12; C2, D21, D22]:

- A1: (A, B2) stabilisable and (C2, A) detectable;
- A2: D12 has full column rank and D21 full row rank;
- A3: [A - jwI, B2; C1, D12] has full column rank for every real w;
- A4: [A - jwI, B1; C2, D21] has full row rank for every real w.

Each failure is reported with what to change, in the manner of
RobustAndOptimalControl.jl's ``hinfassumptions``. A3 and A4 fail exactly
when the system matrix loses rank somewhere on the imaginary axis: when its
normal rank is short, or at an invariant zero on the axis. Both come from the
regular pencil whose generalized eigenvalues are the invariant zeros
(Emami-Naeini and Van Dooren, Automatica 18(4), 1982; SLICOT AB08ND), not
from singular values on a frequency grid: a realisation with a cluster of
eigenvalues near 0 (a weight's pole at 1e-3 rad/s beside a plant's
integrators shifted to the same place) has a pencil whose smallest singular
value at w = 0 is the cube of the cluster's distance, a rank loss on any
grid threshold although no zero exists.

The paper's weighted-sensitivity problem fails A2 (no control penalty: D12 = 0),
A1 (the weight's integrators are not stabilisable through u) and A4 (the
plant's double integrator is not driven by the exogenous input), which is why
``control.hinfsyn`` refuses it; :mod:`hinfdesign.synthesis.riccati` regularises it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = ["Assumption", "check_hinf_assumptions", "require_hinf_assumptions"]

# A singular value below this, relative to the largest, counts as rank loss.
_RANK_RTOL = 1e-9
# Eigenvalues with real part >= -this (relative to their modulus) are treated as not stable.
_STABILITY_RTOL = 1e-12
# An invariant zero with |Re| <= this times (1 + |zero|) lies on the imaginary axis (the tolerance of
# hinfdesign.numerics.coprime.IMAGINARY_AXIS_TOL, on the same scaled plant).
_AXIS_RTOL = 1e-8


@dataclass(frozen=True)
class Assumption:
    """One assumption: its label, verdict, and what to change when it fails."""

    name: str
    holds: bool
    detail: str
    fix: str

    def __str__(self) -> str:
        return f"{self.name}: {'holds' if self.holds else 'FAILS'} ({self.detail})" + ("" if self.holds else
                                                                                     f"; {self.fix}")


def _rank_deficient(matrix: np.ndarray, *, columns: bool) -> bool:
    if matrix.size == 0:
        return False
    sv = np.linalg.svd(matrix, compute_uv=False)
    full = matrix.shape[1] if columns else matrix.shape[0]
    if sv.size < full:
        return True
    return bool(sv[full - 1] <= _RANK_RTOL * max(sv[0], 1.0))


def _axis_rank_loss(a, b, c, d, *, columns: bool) -> float | None:
    """A frequency (scaled) where [A - jwI, B; C, D] loses column (row) rank, or None (module docstring)."""
    import scipy.linalg
    import slycot

    n, m, p = a.shape[0], b.shape[1], c.shape[0]
    nu, rank, *_, af, bf = slycot.ab08nd(n, m, p, a, b, c, d, equil="S")
    if rank < (m if columns else p):
        return 0.0
    zeros = scipy.linalg.eigvals(af[:nu, :nu], bf[:nu, :nu]) if nu else np.zeros(0, dtype=complex)
    zeros = zeros[np.isfinite(zeros)]
    on_axis = zeros[np.abs(zeros.real) <= _AXIS_RTOL * (1.0 + np.abs(zeros))]
    return float(np.min(np.abs(on_axis.imag))) if on_axis.size else None


def _unstable_modes(a: np.ndarray) -> np.ndarray:
    eig = np.linalg.eigvals(a)
    return eig[eig.real >= -_STABILITY_RTOL * np.maximum(np.abs(eig), 1.0)]


def check_hinf_assumptions(plant, *, nmeas: int = 1, ncon: int = 1) -> tuple[Assumption, ...]:
    """Check A1-A4 for the generalized plant ``plant`` (inputs [w; u], outputs [z; y])."""
    a, b, c, d = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    n = a.shape[0]
    b1, b2 = b[:, :-ncon], b[:, -ncon:]
    c1, c2 = c[:-nmeas, :], c[-nmeas:, :]
    d12, d21 = d[:-nmeas, -ncon:], d[-nmeas:, :-ncon]
    eye = np.eye(n)
    unstable = _unstable_modes(a)
    stabilisable = not any(_rank_deficient(np.hstack([a - lam * eye, b2]), columns=False) for lam in unstable)
    detectable = not any(_rank_deficient(np.vstack([a - lam * eye, c2]), columns=True) for lam in unstable)
    a3 = _axis_rank_loss(a, b2, c1, d12, columns=True)
    a4 = _axis_rank_loss(a, b1, c2, d21, columns=False)
    return (
        Assumption("A1 (A, B2) stabilisable", stabilisable,
                   f"{unstable.size} mode(s) with Re >= 0" if unstable.size else "A is stable",
                   "move weight poles on the imaginary axis into the left half-plane (epsilon > 0)"),
        Assumption("A1 (C2, A) detectable", detectable,
                   f"{unstable.size} mode(s) with Re >= 0" if unstable.size else "A is stable",
                   "make every unstable mode visible in the measurement"),
        Assumption("A2 D12 full column rank", not _rank_deficient(d12, columns=True), f"D12 = {d12.ravel()}",
                   "penalise the control signal at infinite frequency (a control weight with nonzero "
                   "feedthrough, rho > 0)"),
        Assumption("A2 D21 full row rank", not _rank_deficient(d21, columns=False), f"D21 = {d21.ravel()}",
                   "add measurement noise to the exogenous inputs"),
        Assumption("A3 no imaginary-axis zeros of (A, B2, C1, D12)", a3 is None,
                   f"rank lost at w = {a3:.4g} (scaled)" if a3 is not None else "no zero on the axis",
                   "shift the imaginary-axis poles (epsilon > 0) or add a control penalty"),
        Assumption("A4 no imaginary-axis zeros of (A, B1, C2, D21)", a4 is None,
                   f"rank lost at w = {a4:.4g} (scaled)" if a4 is not None else "no zero on the axis",
                   "drive the plant's imaginary-axis modes from the exogenous input (shift the plant's poles, "
                   "epsilon > 0)"),
    )


def require_hinf_assumptions(plant, *, nmeas: int = 1, ncon: int = 1) -> tuple[Assumption, ...]:
    """Return the checks, or raise InvalidArgumentError naming the first failing assumption and the fix."""
    checks = check_hinf_assumptions(plant, nmeas=nmeas, ncon=ncon)
    for check in checks:
        if not check.holds:
            raise InvalidArgumentError("problem", check.name, f"satisfied for Riccati synthesis ({check.detail}); "
                                                              f"{check.fix}")
    return checks
