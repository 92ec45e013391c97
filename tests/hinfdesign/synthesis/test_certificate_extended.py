r"""The certificate on a near pole-zero cancellation, against an independent 40-digit evaluation (mpmath).

Plant G = (s - z)/(s - p), z = 1, p = 1 + 1e-6 (an RHP zero and an RHP pole 1e-6 apart), W1 = (s/2 + 1)/(s + 0.01),
one block ||W1 S||. S must be stable with S(p) = 0 and S(z) = 1 (Skogestad and Postlethwaite 2005, Thm 5.3).
With the all-pass B_p = (s - p)/(s + p), S = B_p S_t, so ||W1 S|| = ||W1 S_t|| >= |W1(z)| |S_t(z)| =
|W1(z)| |z + p|/|z - p| (maximum modulus), and S = B_p (z + p)/(z - p) W1(z)/W1(s) attains it (stable, biproper,
S(p) = 0, S(z) = 1). Hence the optimum, attained:

    gamma* = |W1(1)| (2 + 1e-6)/1e-6 = (1.5/1.01) * 2000001 = 2,970,298.515...

The float64 realisation of the weighted closed loop of an optimal controller nearly cancels the pole at p
against the zero at z, which shifts its Hamiltonian peak by 1e-3 relative; the certificate must report the
returned controller's true norm, here computed independently: |W1/(1 + G C)| evaluated in 40-digit mpmath
from the controller's matrices on a dense log grid and maximised locally (mpmath's own findroot of the
derivative in log omega).
"""

import math

import control
import mpmath
import numpy as np
import pytest

from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from hinfdesign.synthesis.registry import synthesize

Z, P = 1.0, 1.0 + 1e-6
GAMMA_STAR = (1.5 / 1.01) * (Z + P) / (P - Z)


def _true_norm(controller) -> float:
    """sup_w |W1 S(j w)| at 40 digits: dense grid, then a local maximisation around its largest points.

    C(s) = D + sum_i (C r_i)(l_i B)/(s - lambda_i) from the eigendecomposition A = R diag(lambda) R^-1
    computed by mpmath at 40 digits (l_i the rows of R^-1): exact partial fractions of the given realisation,
    cheap to evaluate at many frequencies.
    """
    with mpmath.workdps(40):
        a, b, c, d = (mpmath.matrix(np.atleast_2d(np.asarray(x, dtype=float)).tolist())
                      for x in (controller.A, controller.B, controller.C, controller.D))
        n = int(controller.nstates)
        eigenvalues, right = mpmath.eig(a)
        left = mpmath.inverse(right)
        residues = [(c * right[:, i])[0, 0] * (left[i, :] * b)[0, 0] for i in range(n)]
        p = mpmath.mpf(P)

        def gain(log_w):
            s = mpmath.mpc(0, mpmath.exp(log_w))
            k = d[0, 0] + mpmath.fsum(r / (s - lam) for r, lam in zip(residues, eigenvalues))
            g = (s - 1) / (s - p)
            w1 = (s / 2 + 1) / (s + mpmath.mpf(0.01))
            return abs(w1 / (1 + g * k))

        grid = [mpmath.mpf(x) for x in np.linspace(math.log(1e-5), math.log(1e5), 2000)]
        values = [gain(x) for x in grid]
        best = max(values)
        for i in sorted(range(len(grid)), key=lambda j: -values[j])[:3]:
            lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
            try:
                x = mpmath.findroot(lambda t: mpmath.diff(gain, t), (lo + hi) / 2)
            except (ValueError, ZeroDivisionError):
                continue
            if lo <= mpmath.re(x) <= hi:
                best = max(best, gain(mpmath.re(x)))
        return float(best)


def test_reported_gamma_is_the_returned_controllers_true_norm():
    # Youla on the problem's own basis (no Riccati or LMI start: the certificate is under test, not the starts)
    problem = mixed_sensitivity_problem(control.tf([1.0, -Z], [1.0, -P]), w1=control.tf([0.5, 1.0], [1.0, 0.01]))
    result = synthesize(problem, method="youla", warm_start="none")
    true_norm = _true_norm(result.controller)
    assert result.closed_loop_stable
    assert result.gamma == pytest.approx(true_norm, rel=1e-6)
    assert true_norm >= GAMMA_STAR * (1 - 1e-9)  # no controller beats the optimum
    assert result.gamma <= GAMMA_STAR * (1 + 1e-2)
