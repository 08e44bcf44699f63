"""Dense linear algebra on small matrices (n ≲ 10), compiled with numba.

At these sizes a numpy or LAPACK call costs microseconds of dispatch for
nanoseconds of arithmetic; the control loops call these thousands of times
per simulated second. Results are written into caller-provided arrays so the
hot paths allocate nothing.
"""

import math

import numpy as np
from numba import njit


@njit(cache=True)
def cholesky_solve(G, rhs, out):
    """Solves G X = rhs for a symmetric positive-definite G (m, m), rhs (m, k),
    into out (m, k). Returns False, leaving out undefined, when G is not
    numerically positive definite (a pivot ≤ 0)."""
    m = G.shape[0]
    L = np.zeros((m, m))
    for j in range(m):
        d = G[j, j]
        for p in range(j):
            d -= L[j, p] * L[j, p]
        if not d > 0.0:
            return False
        L[j, j] = np.sqrt(d)
        for i in range(j + 1, m):
            s = G[i, j]
            for p in range(j):
                s -= L[i, p] * L[j, p]
            L[i, j] = s / L[j, j]
    for c in range(rhs.shape[1]):
        for i in range(m):  # L y = rhs
            s = rhs[i, c]
            for p in range(i):
                s -= L[i, p] * out[p, c]
            out[i, c] = s / L[i, i]
        for i in range(m - 1, -1, -1):  # Lᵀ x = y
            s = out[i, c]
            for p in range(i + 1, m):
                s -= L[p, i] * out[p, c]
            out[i, c] = s / L[i, i]
    return True


@njit(cache=True)
def gram_into(A, G):
    """G = A Aᵀ for A (m, n), symmetric (m, m)."""
    m, n = A.shape
    for i in range(m):
        for j in range(i + 1):
            s = 0.0
            for p in range(n):
                s += A[i, p] * A[j, p]
            G[i, j] = s
            G[j, i] = s


@njit(cache=True)
def smallest_singular_value(J):
    """σ_min of J (m × n, m ≤ n) as √λ_min(J Jᵀ) (0 where round-off makes it < 0);
    λ_min in closed form for m ≤ 2, by LAPACK's eigvalsh otherwise."""
    m = J.shape[0]
    G = np.empty((m, m))
    gram_into(J, G)
    if m == 1:
        e = G[0, 0]
    elif m == 2:
        h = 0.5 * (G[0, 0] - G[1, 1])
        e = 0.5 * (G[0, 0] + G[1, 1]) - math.sqrt(h * h + G[0, 1] * G[0, 1])
    else:
        e = np.linalg.eigvalsh(G)[0]
    return math.sqrt(e) if e > 0.0 else 0.0


@njit(cache=True)
def damped_right_pinv(A, damping_sq, out):
    """out (n, m) = Aᵀ (A Aᵀ + λ² I)⁻¹ for A (m, n).

    With λ = 0 and A of full row rank this is the Moore–Penrose
    pseudo-inverse A^†. When A Aᵀ + λ² I is singular (A rank-deficient and
    λ = 0) it falls back to the SVD pseudo-inverse, which is A^† in every case.
    """
    m, n = A.shape
    G = np.empty((m, m))
    gram_into(A, G)
    for i in range(m):
        G[i, i] += damping_sq
    X = np.empty((m, n))
    if cholesky_solve(G, np.ascontiguousarray(A), X):
        for i in range(n):
            for j in range(m):
                out[i, j] = X[j, i]
    else:
        out[:, :] = np.linalg.pinv(np.ascontiguousarray(A))


@njit(cache=True)
def matmul_into(A, B, out):
    """out = A B for A (r, p), B (p, c)."""
    for i in range(A.shape[0]):
        for j in range(B.shape[1]):
            s = 0.0
            for p in range(A.shape[1]):
                s += A[i, p] * B[p, j]
            out[i, j] = s
