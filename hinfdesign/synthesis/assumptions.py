r"""The standard assumptions of two-Riccati H-infinity synthesis, checked one by one.

Zhou, Doyle and Glover, *Robust and Optimal Control* (1996), Sections 14.1 and
16.1, for P = [A, B1, B2; C1, D11, D12; C2, D21, D22]:

- A1: (A, B2) stabilisable and (C2, A) detectable;
- A2: D12 has full column rank and D21 full row rank;
- A3: [A - jwI, B2; C1, D12] has full column rank for every real w;
- A4: [A - jwI, B1; C2, D21] has full row rank for every real w.

Each failure is reported with what to change, in the manner of
RobustAndOptimalControl.jl's ``hinfassumptions``. A3 and A4 can only fail
where the pencil loses rank; the check evaluates the smallest singular value
at w = 0, at the imaginary parts of the eigenvalues of A, and on a log grid
spanning the eigenvalues' magnitudes, relative to the matrix norm.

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
    eig = np.linalg.eigvals(a)
    mags = np.abs(eig[np.abs(eig) > 0])
    lo, hi = (mags.min() / 100, mags.max() * 100) if mags.size else (1e-3, 1e3)
    omegas = np.unique(np.concatenate([[0.0], np.abs(eig.imag), np.geomspace(lo, hi, 200)]))
    a3 = [w for w in omegas if _rank_deficient(np.block([[a - 1j * w * eye, b2], [c1, d12]]), columns=True)]
    a4 = [w for w in omegas if _rank_deficient(np.block([[a - 1j * w * eye, b1], [c2, d21]]), columns=False)]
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
        Assumption("A3 no imaginary-axis zeros of (A, B2, C1, D12)", not a3,
                   f"rank lost at w = {a3[0]:.4g} rad/s" if a3 else "full column rank on the grid",
                   "shift the imaginary-axis poles (epsilon > 0) or add a control penalty"),
        Assumption("A4 no imaginary-axis zeros of (A, B1, C2, D21)", not a4,
                   f"rank lost at w = {a4[0]:.4g} rad/s" if a4 else "full row rank on the grid",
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
