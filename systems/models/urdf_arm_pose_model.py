"""The URDF arm's main task with orientation rows: x = [p_WE; φ] (6), φ
(rad) the exponential coordinates of the end effector's orientation R_WE
relative to a reference orientation R_0 (fixed, e.g. R_WE at the initial
state):

    R_WE = exp(φ̂) R_0,   ω_WE = J_l(φ) φ̇,   φ̇ = J_l⁻¹(φ) ω,

J_l the left Jacobian of SO(3). So ẋ = J q̇ with J = [J_v; J_l⁻¹ J_ω] and
ẍ = J q̈ + J̇ q̇ with the orientation rows of J̇ q̇ = J_l⁻¹ α_bias +
(d/dt J_l⁻¹) ω, and x − x_d is the tracking error the controllers already
use (a valid one for |φ| < π: keep R_0 near the task's orientations).

    J_l⁻¹(φ) = I − ½ φ̂ + c(θ) φ̂²,   c(θ) = 1/θ² − cot(θ/2) / (2θ),   θ = |φ|

∂J/∂q is closed form too: the position rows as in UrdfArmModel, and for the
orientation rows ∂(J_l⁻¹ J_ω)/∂q_k = (∂_k J_l⁻¹) J_ω + J_l⁻¹ ∂J_ω/∂q_k with
∂ω_j/∂q_k = ω_k × ω_j for k < j (0 otherwise) and ∂_k J_l⁻¹ the rate of J_l⁻¹
along φ̇ = column k of J_l⁻¹ J_ω.
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from systems.models.urdf_arm_model import UrdfArmModel, jacobian_derivatives_from_spatial

TASK_DIM = 6
# rad: below it c(θ) and c'(θ) by their series, whose next terms are below 1e-18 there
# (the closed form cancels: its relative error is ~1e-16 · 12/θ²).
_SMALL = 1e-2


def hat(w):
    """ŵ (3×3) with ŵ u = w × u."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def so3_log(R):
    """φ (3, rad) with exp(φ̂) = R, |φ| ≤ π (ValueError near π, where the
    coordinates end: choose R_0 nearer the orientation)."""
    cos = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    theta = np.arccos(cos)
    axis_sin = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if theta < 1e-4:
        return axis_sin * (1.0 + theta * theta / 6.0)  # θ / sin θ, next term θ⁴ 7/360
    if np.pi - theta < 1e-6:
        raise ValueError(f"so3_log: the rotation is {theta:.6f} rad, at the end of the "
                         f"exponential coordinates (π)")
    return axis_sin * (theta / np.sin(theta))


def _c_and_rate(theta):
    """c(θ) (module doc) and dc/dθ."""
    if theta < _SMALL:
        t2 = theta * theta
        return 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0, theta * (1.0 / 360.0 + t2 / 7560.0)
    cot = 1.0 / np.tan(0.5 * theta)
    c = 1.0 / theta ** 2 - cot / (2.0 * theta)
    dc = -2.0 / theta ** 3 + cot / (2.0 * theta ** 2) + 1.0 / (4.0 * theta * np.sin(0.5 * theta) ** 2)
    return c, dc


def left_jacobian_inverse(phi):
    """J_l⁻¹(φ) (3×3): φ̇ = J_l⁻¹ ω for R = exp(φ̂) R_0, ω in the world."""
    P = hat(phi)
    c, _ = _c_and_rate(np.linalg.norm(phi))
    return np.eye(3) - 0.5 * P + c * (P @ P)


def left_jacobian_inverse_rate(phi, phi_dot):
    """d/dt J_l⁻¹(φ) (3×3) along φ̇."""
    P, Pd = hat(phi), hat(phi_dot)
    theta = np.linalg.norm(phi)
    c, dc = _c_and_rate(theta)
    # dc/dt = (dc/dθ / θ) (φ · φ̇), dc/dθ / θ by its series at small θ
    dc_over = dc / theta if theta >= _SMALL else 1.0 / 360.0 + theta * theta / 7560.0
    return -0.5 * Pd + dc_over * (phi @ phi_dot) * (P @ P) + c * (Pd @ P + P @ Pd)


class UrdfArmPoseModel(UrdfArmModel):
    """UrdfArmModel whose main task is the pose x = [p_WE; φ] (module doc),
    task_dim = 6. R_0 (3×3 rotation): the reference orientation (default:
    the end effector's at q = 0)."""

    task_dim = TASK_DIM

    def __init__(self, plant, end_effector, R_0=None):
        super().__init__(plant, end_effector)
        if R_0 is None:
            R_0 = self.end_effector.CalcPoseInWorld(self._query_context).rotation().matrix()
        self.R_0 = np.array(R_0, dtype=float)

    def _phi(self, context):
        R = self.end_effector.CalcPoseInWorld(context).rotation().matrix()
        return so3_log(R @ self.R_0.T)

    def kinematics(self, q):
        """(x (6), J (6, n)), new arrays."""
        context = self._query_context
        self.plant.SetPositions(context, q)
        x = np.concatenate([self.end_effector.CalcPoseInWorld(context).translation(),
                            self._phi(context)])
        spatial = self._spatial_jacobian(context)
        return x, np.vstack([spatial[3:], left_jacobian_inverse(x[3:]) @ spatial[:3]])

    def jacobian_derivatives(self, q):
        """dJ (n, 6, n), dJ[k] = ∂J/∂q_k (exact, module doc)."""
        context = self._query_context
        self.plant.SetPositions(context, q)
        spatial = self._spatial_jacobian(context)
        phi = self._phi(context)
        A = left_jacobian_inverse(phi)
        omega = spatial[:3]
        J_phi = A @ omega
        n = spatial.shape[1]
        dJ = np.empty((n, TASK_DIM, n))
        dJ[:, :3] = jacobian_derivatives_from_spatial(spatial)
        for k in range(n):
            d_omega = np.zeros((3, n))
            d_omega[:, k + 1:] = np.cross(omega[:, k], omega[:, k + 1:].T).T
            dJ[k, 3:] = left_jacobian_inverse_rate(phi, J_phi[:, k]) @ omega + A @ d_omega
        return dJ

    def _task(self):
        if self._tip is None:
            ctx, world = self.context, self._world
            X = self.end_effector.CalcPoseInWorld(ctx)
            phi = so3_log(X.rotation().matrix() @ self.R_0.T)
            spatial = self._spatial_jacobian(ctx)
            bias = self.plant.CalcBiasSpatialAcceleration(
                ctx, JacobianWrtVariable.kV, self.end_effector, self._origin, world,
                world).get_coeffs()  # [α; a] at q̈ = 0
            A = left_jacobian_inverse(phi)
            omega = spatial[:3] @ self._qdot
            phi_dot = A @ omega
            x = np.concatenate([X.translation(), phi])
            J = np.vstack([spatial[3:], A @ spatial[:3]])
            Jdot_qdot = np.concatenate([bias[3:], A @ bias[:3]
                                        + left_jacobian_inverse_rate(phi, phi_dot) @ omega])
            self._tip = (x, J, Jdot_qdot)
        return self._tip
