r"""Orthonormal Laguerre functions, the finite basis of the Youla parameter Q.

The continuous-time Laguerre functions with pole p > 0,

    L_k(s) = sqrt(2 p) / (s + p) * ((s - p) / (s + p))^k,     k = 0, 1, ...,

are orthonormal in H2 and complete in RH2 (Wahlberg 1991; Boyd and Barratt,
*Linear Controller Design*, Ch. 15, use them for the Ritz approximation of
the Q-parameter). Unlike the power basis (p/(s+p))^k, whose Gram matrix is a
Hilbert-like matrix with a condition number growing exponentially in k, the
Laguerre basis has Gram matrix I and |L_k(j w)| = sqrt(2p/(w^2+p^2)) for every k.

A realisation of the vector [L_0 ... L_{N-1}]^T is x' = A x + B u, y = x with

    A = -p (I + 2 tril(ones, -1)),    B = sqrt(2 p) ones,

(each stage is the previous one through the all-pass (s-p)/(s+p) = 1 - 2p/(s+p)),
whose controllability Gramian is exactly I.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_positive

__all__ = ["LaguerreBasis", "laguerre_basis", "basis_parameter"]


@dataclass(frozen=True)
class LaguerreBasis:
    """The functions 1 (if ``constant``), L_0, ..., L_{size-1} with pole ``pole``.

    A parameter Q = sum_i c_i phi_i is represented by its coefficient vector c
    (constant term first when ``constant`` is true).
    """

    pole: float
    size: int
    constant: bool = True

    @property
    def dimension(self) -> int:
        """Number of coefficients (size, plus one for the constant)."""
        return self.size + int(self.constant)

    def evaluate(self, omega) -> np.ndarray:
        """phi_i(j omega) for every basis function.

        Parameters
        ----------
        omega : array_like
            Frequencies (rad/s); inf gives the limits (1, 0, ..., 0) with the constant, zeros without.

        Returns
        -------
        numpy.ndarray
            Complex, shape (len(omega), dimension).
        """
        omega = np.asarray(omega, dtype=float).ravel()
        out = np.zeros((omega.size, self.dimension), dtype=complex)
        finite = np.isfinite(omega)
        s = 1j * omega[finite]
        p = self.pole
        first = np.sqrt(2.0 * p) / (s + p)
        ratio = (s - p) / (s + p)
        offset = int(self.constant)
        if self.constant:
            out[:, 0] = 1.0
        if self.size:
            out[np.flatnonzero(finite)[:, None], offset + np.arange(self.size)[None, :]] = \
                first[:, None] * ratio[:, None] ** np.arange(self.size)[None, :]
        return out

    def state_space(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B) with [L_0 .. L_{size-1}]^T = (sI - A)^-1 B (module docstring).

        Returns
        -------
        a, b : numpy.ndarray
            A (size, size) lower triangular, B (size, 1).
        """
        p = self.pole
        a = -p * (np.eye(self.size) + 2.0 * np.tril(np.ones((self.size, self.size)), -1))
        b = np.full((self.size, 1), np.sqrt(2.0 * p))
        return a, b

    def parameter(self, coefficients) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A state-space realisation (A, B, C, D) of Q = sum_i c_i phi_i.

        Parameters
        ----------
        coefficients : array_like
            c, one per basis function (the constant first when the basis has it).

        Returns
        -------
        a, b, c, d : numpy.ndarray
            The realisation of :meth:`state_space` with C = the Laguerre coefficients and D the constant's.
        """
        return basis_parameter(self, coefficients)

    def to_dict(self) -> dict:
        """The basis' size, pole and constant flag.

        Returns
        -------
        dict
        """
        return {"pole": self.pole, "size": self.size, "constant": self.constant}

    def __str__(self) -> str:
        return f"Laguerre basis: {self.size} functions with pole {self.pole:g}" + \
            (" plus a constant" if self.constant else "")


def basis_parameter(basis, coefficients) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of Q = sum_i c_i phi_i for any basis with ``state_space``, ``dimension`` and ``constant``."""
    c = np.asarray(coefficients, dtype=float).ravel()
    if c.size != basis.dimension:
        raise InvalidArgumentError("coefficients", f"length {c.size}", f"a vector of length {basis.dimension}")
    a, b = basis.state_space()
    d = np.array([[c[0] if basis.constant else 0.0]])
    return a, b, c[int(basis.constant):][None, :], d


def laguerre_basis(size: int, pole: float, *, constant: bool = True) -> LaguerreBasis:
    """An orthonormal Laguerre basis of ``size`` functions with pole ``pole`` > 0.

    Parameters
    ----------
    size : int
        Number of Laguerre functions L_0 .. L_{size-1}.
    pole : float
        Their pole -p (rad/s), p > 0.
    constant : bool, optional
        Prepend the constant function 1 (a biproper Q).

    Returns
    -------
    LaguerreBasis

    Raises
    ------
    InvalidArgumentError
        If ``size`` is not an integer >= 0 or ``pole`` is not > 0 (a pole <= 0
        would make the basis unstable, so Q would not be in RH-infinity).

    References
    ----------
    Wahlberg, "System identification using Laguerre models", IEEE TAC 36(5), 1991;
    Boyd and Barratt, *Linear Controller Design*, 1991, Ch. 15.
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 0:
        raise InvalidArgumentError("basis size", size, "an integer >= 0")
    if not constant and size == 0:
        raise InvalidArgumentError("basis size", size, "an integer >= 1 when there is no constant term")
    try:
        pole = require_positive("basis pole", pole)
    except InvalidArgumentError:
        raise InvalidArgumentError("basis pole", pole,
                                   "a finite number > 0 (the Laguerre pole -p must be stable); "
                                   "try the plant's bandwidth, e.g. omega_a") from None
    return LaguerreBasis(pole=pole, size=int(size), constant=constant)
