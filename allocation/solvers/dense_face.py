"""Is a face of the allocation problem a point? Rank certificates of its equality rows.

A face ``{f in box : E_R f_R = E_R f1_R}`` (free forces ``R``) is the point
``f1`` where ``E_R`` has full column rank. :func:`clearly_full_column_rank`
certifies that cheaply from the Gram matrix ``E^T E`` (a determinant bound,
no SVD); what it does not certify goes to :func:`row_basis`, an SVD whose
orthonormal rows then write the face with independent equalities only.
Used by the least-error face (step 2) and the LP tie-break (stage 3) of
:mod:`allocation.solvers.dense`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["clearly_full_column_rank", "row_basis", "FACE_RANK", "POINT_CERTIFICATE"]

# Singular values of the face's equality rows on the free forces below this
# times ||E||_F (all forces) are round-off of a dependent row (one implied by
# the fixed bounds); dropping one lets the torque move by at most this relative.
FACE_RANK = 1e-10
# A face is taken to be the point f1 without an SVD when the smallest singular value of its equality
# rows on the free forces certainly exceeds this times ||E|| (clearly_full_column_rank).
POINT_CERTIFICATE = 1e-6


def clearly_full_column_rank(gram: np.ndarray, free: np.ndarray, rows: int) -> bool:
    """Whether ``E[:, free]`` certainly has full column rank, from ``gram = E^T E`` (no LAPACK call).

    ``lambda_min(G) >= det(G) / trace(G)^(r-1)`` for ``G = E_R^T E_R`` (the other eigenvalues are at most
    the trace); ``det`` is the product of the pivots of Gaussian elimination. The Gram matrix resolves
    singular values only down to ~1e-8 ||E||, so the certificate asks POINT_CERTIFICATE ||E||; what it
    does not certify goes to the SVD (:func:`row_basis`).

    Parameters
    ----------
    gram : numpy.ndarray, shape (m, m)
        E^T E for the full ``E``.
    free : numpy.ndarray
        Indices of the free columns.
    rows : int
        Number of rows of ``E``.

    Returns
    -------
    bool
        True only when certified; False means "ask the SVD".
    """
    r = free.size
    if r > rows:
        return False
    if r > 3:  # Cholesky by LAPACK beats r^3 / 3 Python operations here; the pivots are diag(L)^2
        from scipy.linalg import lapack

        sub = gram[np.ix_(free, free)]
        factor, info = lapack.dpotrf(sub, lower=1)
        if info != 0:
            return False
        det = float(np.prod(np.diag(factor))) ** 2
        return det > POINT_CERTIFICATE**2 * float(np.trace(gram)) * float(np.trace(sub)) ** (r - 1)
    full = gram.tolist()
    cols = free.tolist()
    G = [[full[a][b] for b in cols] for a in cols]
    trace = sum(G[i][i] for i in range(r))
    det = 1.0
    for k in range(r):
        pivot = G[k][k]
        if pivot <= 0.0:
            return False
        det *= pivot
        for i in range(k + 1, r):
            ratio = G[i][k] / pivot
            for j in range(k + 1, r):
                G[i][j] -= ratio * G[k][j]
    floor = POINT_CERTIFICATE**2 * sum(full[i][i] for i in range(len(full)))  # ||E||_F^2 = trace(E^T E)
    return det > floor * trace ** (r - 1)


def row_basis(E: np.ndarray, free: np.ndarray) -> np.ndarray:
    """An orthonormal basis (rows) of the row space of ``E[:, free]``, singular values below FACE_RANK ||E|| dropped.

    Parameters
    ----------
    E : numpy.ndarray
        The face's equality rows.
    free : numpy.ndarray
        Indices of the free columns.

    Returns
    -------
    numpy.ndarray, shape (rank, free.size)
    """
    from scipy.linalg import lapack  # LAPACK's dgesdd without numpy.linalg's wrapper: half the time here

    sub = E[:, free]
    tol = FACE_RANK * float(np.sqrt((E * E).sum()))
    if free.size == 1:
        return np.ones((1, 1)) if float(np.sqrt((sub * sub).sum())) > tol else np.zeros((0, 1))
    _, sv, vt, info = lapack.dgesdd(sub, full_matrices=0)
    if info != 0:
        _, sv, vt = np.linalg.svd(sub, full_matrices=False)
    return vt[:int((sv > tol).sum())]
