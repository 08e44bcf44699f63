"""The differential-drive base's rolling constraints and the reduction of the
robot's dynamics to its independent speeds (seed 000, Liu and Li 2006,
Eqs. 14–17; coordinates as in systems.plants.mobile_manipulator):

    A(ξ) ξ̇ = 0 with
          [ -sinφ   cosφ   0   0   0 ]   lateral velocity of the axle midpoint
      A = [  cosφ   sinφ  -b  -r   0 ]   slip velocity of the left contact
          [  cosφ   sinφ   b   0  -r ]   slip velocity of the right contact

    S(ξ) (5×2): the null space of A, ξ̇ = S [φ̇_L, φ̇_R]ᵀ;  S̄ = blockdiag(S, I3),
    ζ̇ = S̄(ζ) q̇,  ζ̈ = S̄ q̈ + Ṡ̄ q̇.

Reduced dynamics (the constraint forces Aᵀλ drop out since S̄ᵀ Āᵀ = 0):

    M̄ q̈ + V̄ q̇ + Ḡ = S̄ᵀ B τ = τ,   M̄ = S̄ᵀ M S̄,
    V̄ q̇ = S̄ᵀ (M Ṡ̄ q̇ + C(ζ, ζ̇) ζ̇ + D ζ̇),   Ḡ = −S̄ᵀ τ_g(ζ),

with M, C ζ̇ (the plant's bias term b(ζ̇)), τ_g (gravity) and D (joint
damping) from the plant. V̄ applied to a w ≠ q̇ (the DLS-GPM law's V̄ q̇_dls)
uses for C the Christoffel (Lagrangian) Coriolis matrix, the factorisation
for which dM/dt − 2C is skew, applied to u = S̄ w by polarisation of the
quadratic form b:

    C(ζ, v) u = [b(ζ, v + u) − b(ζ, v − u)] / 4,      v = S̄ q̇,
    V̄(ζ, q̇) w = S̄ᵀ [M Ṡ̄(q̇) w + C(ζ, S̄q̇) S̄ w + D S̄ w],

exact because the Christoffel form is the symmetric bilinear form whose
diagonal is b (b is purely quadratic in v for this robot: a planar joint
with q̇ = v and revolute joints). dM̄/dt − 2V̄ is then skew too.

Plain functions of φ = ξ[2] and the wheel data r (radius) and b (half
track), compiled with numba; `MobileManipulatorModel` evaluates them with
the terms of the plant's compiled tree (systems.models.rigid_body_tree).
"""

import math

import numpy as np
from numba import njit

from systems.plants.mobile_manipulator import NUM_POSITIONS, NUM_REDUCED, PHI, REFERENCE_ROBOT
from systems.primitives.small_linalg import matmul_into


@njit(cache=True)
def fill_constraint_matrix(phi, r, b, A):
    """Writes A(ξ) into the first 5 columns of A (3, ≥ 5); other columns untouched."""
    c, s = math.cos(phi), math.sin(phi)
    A[0, 0], A[0, 1], A[0, 2], A[0, 3], A[0, 4] = -s, c, 0.0, 0.0, 0.0
    A[1, 0], A[1, 1], A[1, 2], A[1, 3], A[1, 4] = c, s, -b, -r, 0.0
    A[2, 0], A[2, 1], A[2, 2], A[2, 3], A[2, 4] = c, s, b, 0.0, -r


@njit(cache=True)
def constraint_bias(phi, xi_dot, out):
    """out (3) = Ȧ(ξ) ξ̇ = φ̇ [−v_fwd, v_lat, v_lat], with v_fwd, v_lat the axle
    midpoint's forward and lateral speed (m/s)."""
    c, s = math.cos(phi), math.sin(phi)
    w = xi_dot[2]
    v_fwd = c * xi_dot[0] + s * xi_dot[1]
    v_lat = -s * xi_dot[0] + c * xi_dot[1]
    out[0] = -w * v_fwd
    out[1] = w * v_lat
    out[2] = w * v_lat


@njit(cache=True)
def fill_reduced_velocity_matrix(phi, r, b, S_bar):
    """Writes S̄(ζ) = blockdiag(S(ξ), I_na) into S_bar (3 + k, k; the reference
    robot: (8, 5), n_a = 3 arm joints): S(ξ) is
    [[r/2 cosφ, r/2 cosφ], [r/2 sinφ, r/2 sinφ], [−r/2b, r/2b], [1, 0], [0, 1]]."""
    S_bar[:, :] = 0.0
    h = 0.5 * r
    c, s = math.cos(phi), math.sin(phi)
    S_bar[0, 0] = S_bar[0, 1] = h * c
    S_bar[1, 0] = S_bar[1, 1] = h * s
    S_bar[2, 0] = -r / (2.0 * b)
    S_bar[2, 1] = r / (2.0 * b)
    for i in range(S_bar.shape[1]):
        S_bar[3 + i, i] = 1.0


@njit(cache=True)
def reduced_velocity_matrix_rate_times(phi, qdot, w, r, b, out):
    """out (8) = Ṡ̄(ζ, q̇) w, Ṡ̄ = dS̄/dt along ζ̇ = S̄ q̇: only the platform's
    translation rows, φ̇ (r/2)(w_L + w_R) [−sinφ, cosφ], φ̇ = r/(2b)(q̇_R − q̇_L).
    With w = q̇ it is the bias Ṡ̄ q̇ of ζ̈ = S̄ q̈ + Ṡ̄ q̇."""
    out[:] = 0.0
    phi_dot = r / (2.0 * b) * (qdot[1] - qdot[0])
    speed = 0.5 * r * (w[0] + w[1])
    out[0] = -math.sin(phi) * phi_dot * speed
    out[1] = math.cos(phi) * phi_dot * speed


def constraint_matrix(xi, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """A(ξ) (3×5); only φ_m = ξ[2] matters."""
    A = np.empty((3, 5))
    fill_constraint_matrix(float(xi[PHI]), r, b, A)
    return A


def reduced_velocity_matrix(zeta, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """S̄(ζ) (8×5): ζ̇ = S̄ q̇."""
    S_bar = np.empty((NUM_POSITIONS, NUM_REDUCED))
    fill_reduced_velocity_matrix(float(zeta[PHI]), r, b, S_bar)
    return S_bar


def kinematic_matrix(xi, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """S(ξ) (5×2): ξ̇ = S [φ̇_L, φ̇_R]ᵀ, A S = 0 (the base block of S̄)."""
    return reduced_velocity_matrix(xi, r, b)[:5, :2].copy()


@njit(cache=True)
def reduce_dynamics(M, bias, gravity, damping, S_bar, Sd_qdot, v, M_bar, V_bar_qdot, G_bar):
    """M̄ = S̄ᵀ M S̄ (5, 5), V̄ q̇ = S̄ᵀ (M Ṡ̄q̇ + C v + D v) (5), Ḡ = −S̄ᵀ τ_g (5).

    Arguments, in order:
        M (8, 8), bias C v (8), gravity τ_g (8), damping diagonal D (8),
        S_bar (8, 5), Sd_qdot Ṡ̄ q̇ (8), v = S̄ q̇ (8); outputs written in place.
    """
    n, k = S_bar.shape
    MS = np.empty((n, k))
    matmul_into(M, S_bar, MS)
    w = np.empty(n)
    for i in range(n):
        s = bias[i] + damping[i] * v[i]
        for j in range(n):
            s += M[i, j] * Sd_qdot[j]
        w[i] = s
    for a in range(k):
        for c in range(k):
            s = 0.0
            for i in range(n):
                s += S_bar[i, a] * MS[i, c]
            M_bar[a, c] = s
        s1 = 0.0
        s2 = 0.0
        for i in range(n):
            s1 += S_bar[i, a] * w[i]
            s2 -= S_bar[i, a] * gravity[i]
        V_bar_qdot[a] = s1
        G_bar[a] = s2


@njit(cache=True)
def reduced_velocity_product_into(M, S_bar, Sdot_w, b_plus, b_minus, damping, u, out):
    """out (k) = V̄ w = S̄ᵀ [M Ṡ̄w + (b(v + u) − b(v − u))/4 + D u], u = S̄ w
    (module docstring: the Christoffel C(v) u by polarisation of the bias b)."""
    n, k = S_bar.shape
    z = np.empty(n)
    for i in range(n):
        s = 0.25 * (b_plus[i] - b_minus[i]) + damping[i] * u[i]
        for j in range(n):
            s += M[i, j] * Sdot_w[j]
        z[i] = s
    for a in range(k):
        s = 0.0
        for i in range(n):
            s += S_bar[i, a] * z[i]
        out[a] = s
