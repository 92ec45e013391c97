r"""Orthonormal rational basis functions with prescribed poles (Takenaka-Malmquist / Kautz).

References: Heuberger, Van den Hof and Bosgra, "A generalized orthonormal basis
for linear dynamical systems", IEEE TAC 40(3), 1995; Ninness and Gustafsson,
"A unifying construction of orthonormal bases for system identification",
IEEE TAC 42(4), 1997; Wahlberg (1994) for the two-pole (Kautz) sections.

Given stable poles lambda_1, lambda_2, ... (a real pole is one section of one
state, a complex pair lambda, conj(lambda) one section of two states), each
section i has a realisation (A_i, B_i) that is *input-normal*,
A_i + A_i^T + B_i B_i^T = 0 (controllability Gramian I); then with C_i = -B_i^T
and D_i = 1 it is all-pass, G_i(s) = 1 - B_i^T (sI - A_i)^-1 B_i with
|G_i(j w)| = 1. The cascade

    phi_i(s) = (sI - A_i)^-1 B_i  G_1(s) ... G_{i-1}(s)

has states that are orthonormal in H2 (Gramian I for the whole cascade, whose
realisation is A[i, i] = A_i, A[i, k] = -B_i B_k^T for k < i, B[i] = B_i) and
span every strictly proper rational function with those poles. Equal real
poles give the Laguerre functions of :mod:`hinfdesign.numerics.laguerre`;
unlike a partial-fraction basis, whose Gram matrix is a Cauchy matrix with
exponentially growing condition number, any set of poles is well conditioned.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg

from hinfdesign.errors import InvalidArgumentError

__all__ = ["OrthonormalBasis", "orthonormal_basis"]


def _section(pole: complex) -> tuple[np.ndarray, np.ndarray]:
    """Input-normal (A_i, B_i) of the section with pole ``pole`` (and its conjugate if complex)."""
    if pole.imag == 0.0:
        p = -pole.real
        return np.array([[-p]]), np.array([[np.sqrt(2.0 * p)]])
    sigma, omega = -pole.real, abs(pole.imag)
    a0 = np.array([[-sigma, omega], [-omega, -sigma]])
    b0 = np.array([[1.0], [0.0]])
    gramian = scipy.linalg.solve_continuous_lyapunov(a0, -b0 @ b0.T)
    lower = np.linalg.cholesky(gramian)
    return np.linalg.solve(lower, a0 @ lower), np.linalg.solve(lower, b0)


@dataclass(frozen=True)
class OrthonormalBasis:
    """The functions 1 (if ``constant``) and the cascade phi_i of ``poles`` (module docstring).

    ``poles`` lists each real pole and one member (Im > 0) of each complex pair; a
    parameter Q = sum_i c_i phi_i is held as its coefficient vector (constant first).
    The same interface as :class:`~hinfdesign.numerics.laguerre.LaguerreBasis`.
    """

    poles: tuple
    constant: bool = True

    @property
    def size(self) -> int:
        """Number of basis functions besides the constant (states of the cascade)."""
        return sum(1 if p.imag == 0.0 else 2 for p in self.poles)

    @property
    def dimension(self) -> int:
        return self.size + int(self.constant)

    @property
    def pole(self) -> float:
        """Geometric mean of the pole moduli (a representative scale)."""
        return float(np.exp(np.mean(np.log(np.abs(self.poles))))) if self.poles else 1.0

    @cached_property
    def _section_list(self):
        return [_section(complex(p)) for p in self.poles]

    def _sections(self):
        return self._section_list

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) with [phi_1 ... phi_size]^T = (sI - A)^-1 B (module docstring)."""
        sections = self._sections()
        a = scipy.linalg.block_diag(*[s[0] for s in sections]) if sections else np.zeros((0, 0))
        b = np.vstack([s[1] for s in sections]) if sections else np.zeros((0, 1))
        offsets = np.cumsum([0] + [s[1].shape[0] for s in sections])
        for i, (_, b_i) in enumerate(sections):
            for k in range(i):
                a[offsets[i]:offsets[i + 1], offsets[k]:offsets[k + 1]] = -b_i @ sections[k][1].T
        return a, b

    def evaluate(self, omega) -> np.ndarray:
        """phi_i(j omega), shape (len(omega), dimension); omega = inf gives (1, 0, ...) (the cascade recursion)."""
        omega = np.asarray(omega, dtype=float).ravel()
        out = np.zeros((omega.size, self.dimension), dtype=complex)
        if self.constant:
            out[:, 0] = 1.0
        finite = np.isfinite(omega)
        s = 1j * omega[finite]
        chain = np.ones(s.size, dtype=complex)
        column = int(self.constant)
        for a_i, b_i in self._sections():
            if a_i.shape[0] == 1:
                resolvent = (b_i[0, 0] / (s - a_i[0, 0]))[:, None]
            else:
                m11, m12, m21, m22 = s - a_i[0, 0], -a_i[0, 1], -a_i[1, 0], s - a_i[1, 1]
                det = m11 * m22 - m12 * m21
                resolvent = np.stack([(m22 * b_i[0, 0] - m12 * b_i[1, 0]) / det,
                                      (m11 * b_i[1, 0] - m21 * b_i[0, 0]) / det], axis=1)
            width = resolvent.shape[1]
            out[finite, column:column + width] = resolvent * chain[:, None]
            chain = chain * (1.0 - resolvent @ b_i[:, 0])
            column += width
        return out

    def parameter(self, coefficients) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return (A, B, C, D) of Q = sum_i c_i phi_i."""
        from hinfdesign.numerics.laguerre import basis_parameter
        return basis_parameter(self, coefficients)

    def to_dict(self) -> dict:
        return {"poles_real": [float(p.real) for p in self.poles], "poles_imag": [float(p.imag) for p in self.poles],
                "size": self.size, "constant": self.constant}

    def __str__(self) -> str:
        return f"orthonormal basis: {self.size} functions on {len(self.poles)} pole sections" + \
            (" plus a constant" if self.constant else "")


def orthonormal_basis(poles, *, constant: bool = True) -> OrthonormalBasis:
    """Return the orthonormal basis of the stable ``poles`` (complex pairs given once, either member).

    Raises
    ------
    InvalidArgumentError
        If a pole is not finite with real part < 0 (Q would not be in RH-infinity).
    """
    out = []
    for p in np.atleast_1d(np.asarray(poles, dtype=complex)):
        if not (np.isfinite(p) and p.real < 0):
            raise InvalidArgumentError("basis poles", complex(p), "finite poles with real part < 0")
        out.append(complex(p.real, abs(p.imag)))
    if not out and not constant:
        raise InvalidArgumentError("basis poles", [], "at least one pole when there is no constant term")
    return OrthonormalBasis(poles=tuple(out), constant=constant)
