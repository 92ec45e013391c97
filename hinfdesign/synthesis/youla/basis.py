r"""The Youla parameter's basis built from the problem: its own poles, several scales, a warm start.

References: Heuberger, Van den Hof and Bosgra (1995) and Ninness and
Gustafsson (1997) (orthonormal bases with prescribed poles,
:mod:`hinfdesign.numerics.orthonormal_basis`); Boyd and Barratt, *Linear
Controller Design* (1991), Ch. 15 (Ritz approximation of Q).

With S = M (X - N Q), the optimal Q has the optimal closed-loop poles, less
any that the factors supply. A finite basis converges fast when its poles are
where those closed-loop poles are, so level ``k`` of the basis holds (scaled
frequency x = s/omega0):

- the coprime factors' poles (roots of f and h): Q must cancel them in S;
- the weights' stable poles and the mirror images of their zeros: an
  optimal W1 S is all-pass-like, so W1's zeros become closed-loop poles
  (S = gamma/W1 for a one-zero plant, :mod:`hinfdesign.paper.analytic`);
- the mirror images of the plant's zeros (Blaschke factors of S);
- the closed-loop poles of a warm-start controller (Riccati or LMI): the
  Youla parameter of that controller lies in the span, so the convex
  program over the basis can do no worse than it;
- real poles log-spaced over the problem's frequencies, from one decade
  below to three above, 2^k per decade (several Laguerre scales at once; the
  upper margin lets an infimum be approached by a fast controller pole);
- from level 1 on, each problem pole above once more (a Laguerre pair).

Each level contains the previous one's poles, so the basis optimum cannot
increase from one level to the next.
"""

from __future__ import annotations

import math

import numpy as np

from hinfdesign.numerics.orthonormal_basis import OrthonormalBasis, orthonormal_basis
from hinfdesign.numerics.polynomials import tf_coefficients, trim

__all__ = ["problem_basis", "problem_poles"]

# Decades of log-spaced poles below the problem's lowest and above its highest frequency.
_SPAN_BELOW = 1.0
_SPAN_ABOVE = 3.0
# A pole is dropped when it is within this relative distance of one already in the basis (same level).
_MERGE_RTOL = 1e-6
# Poles this close to the imaginary axis (relative to their modulus) are moved to this damping.
_MIN_DAMPING = 1e-6


def _stable_image(root: complex) -> complex | None:
    """The left-half-plane image of a nonzero root: itself if stable, else mirrored (None for 0)."""
    if root == 0:
        return None
    real = -abs(root.real)
    if abs(real) < _MIN_DAMPING * abs(root):
        real = -_MIN_DAMPING * abs(root)
    return complex(real, abs(root.imag))


def _roots(poly) -> np.ndarray:
    poly = np.trim_zeros(trim(poly), "b")
    return np.roots(poly) if poly.size > 1 else np.zeros(0, dtype=complex)


def problem_poles(problem, fact, warm_start_poles=()) -> list[complex]:
    """The problem's own basis poles (scaled; one member of each complex pair), module docstring items 1-4."""
    omega0 = problem.omega0
    poles = [complex(r) for r in _roots(fact.f)] + [complex(r) for r in _roots(fact.h)]
    for weight in problem.weights().values():
        num, den = tf_coefficients(weight)
        poles += [complex(r) / omega0 for r in _roots(den)] + [complex(r) / omega0 for r in _roots(num)]
    poles += [complex(r) for r in _roots(fact.n)]
    poles += [complex(p) / omega0 for p in warm_start_poles]
    out = []
    for p in poles:
        image = _stable_image(p)
        if image is None or not math.isfinite(abs(image)):
            continue
        if all(abs(image - q) > _MERGE_RTOL * abs(q) for q in out):
            out.append(image)
    return out


def problem_basis(problem, fact, level: int, *, warm_start_poles=(), frequencies_x=()) -> OrthonormalBasis:
    """The level-``level`` basis (module docstring); ``frequencies_x`` are the problem's scaled frequencies.

    The log-spaced span comes from the problem alone; warm-start poles outside it (a
    regularised Riccati design's very fast poles) are left out.
    """
    own = problem_poles(problem, fact)
    mags = [abs(p) for p in own] + [float(f) for f in frequencies_x if f > 0 and math.isfinite(f)]
    low, high = min(mags) * 10 ** -_SPAN_BELOW, max(mags) * 10 ** _SPAN_ABOVE
    warm = [p for p in problem_poles(problem, fact, warm_start_poles)[len(own):] if low <= abs(p) <= high]
    per_decade = 2 ** level
    count = max(2, int(math.ceil(math.log10(high / low) * per_decade)) + 1)
    spread = [complex(-p) for p in np.geomspace(low, high, count)]
    repeated = own if level >= 1 else []
    return orthonormal_basis(own + warm + repeated + spread)
