"""A fixed-base arm from a URDF (systems.plants.urdf_arm) as the task-space
controllers' model: the interface of systems.models.planar_arm_model
.PlanarArmModel, in 3-D.

The main task is the position of the end-effector frame E in the world,
x = p_WE (3, m), with q̇ = v (n controlled joints), S̄ = I, Ṡ̄ = 0:

    ẋ = J q̇,   ẍ = J q̈ + J̇ q̇,

J the translational Jacobian of E's origin and J̇ q̇ its bias acceleration
(Drake's CalcJacobianTranslationalVelocity and CalcBiasTranslationalAcceleration).
With the spatial Jacobian of E, column j = [ω_j; v_j] (ω_j the joint's unit
axis z_j for a revolute joint, 0 for a prismatic one; v_j = z_j × (p_E − o_j)
or z_j), the derivatives of J are closed form for any tree whose velocity
order is topological (Drake's):

    ∂v_j/∂q_k = ω_min(j,k) × v_max(j,k),

(the joint nearer the base rotates the farther one's column; joints off E's
path have zero columns, and the formula gives 0 for them). The dynamics are
the plant's (systems.models.model_queries.FixedBaseDynamics). For the
secondary objectives: `critical_points` (the joints' child-link origins and
E) and `arm_limits` (the URDF's position, velocity and effort limits); with
orientation rows: systems.models.urdf_arm_pose_model.
"""

import dataclasses as dc

import numpy as np
from numba import njit
from pydrake.multibody.tree import JacobianWrtVariable

from systems.models.model_queries import FixedBaseDynamics, ModelQueries
from systems.models.rigid_body_tree import joint_damping

TASK_DIM = 3


@njit(cache=True)
def jacobian_derivatives_from_spatial(J_spatial):
    """dJ (n, 3, n), dJ[k, :, j] = ∂v_j/∂q_k = ω_min(j,k) × v_max(j,k), from
    the spatial Jacobian [ω; v] (6×n) of a point (module doc)."""
    n = J_spatial.shape[1]
    dJ = np.empty((n, 3, n))
    for k in range(n):
        for j in range(n):
            a, b = min(j, k), max(j, k)
            wx, wy, wz = J_spatial[0, a], J_spatial[1, a], J_spatial[2, a]
            vx, vy, vz = J_spatial[3, b], J_spatial[4, b], J_spatial[5, b]
            dJ[k, 0, j] = wy * vz - wz * vy
            dJ[k, 1, j] = wz * vx - wx * vz
            dJ[k, 2, j] = wx * vy - wy * vx
    return dJ


@dc.dataclass(frozen=True)
class ArmLimits:
    """The limits of a fixed-base arm's joints, each (n,) in the plant's
    velocity order: positions lower, upper (rad or m), speeds velocity
    (rad/s or m/s, symmetric: |q̇| ≤ velocity), efforts effort (N m or N,
    |τ| ≤ effort); ±∞ where the URDF gives none."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def arm_limits(plant):
    """ArmLimits of a finalized fixed-base plant (q̇ = v): Drake's joint
    limits (a URDF's <limit lower upper velocity>) and each joint's
    actuator effort limit (<limit effort>; ∞ for an unactuated joint)."""
    effort = np.full(plant.num_velocities(), np.inf)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        effort[actuator.joint().velocity_start()] = actuator.effort_limit()
    velocity = np.minimum(-plant.GetVelocityLowerLimits(), plant.GetVelocityUpperLimits())
    return ArmLimits(plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits(), velocity,
                     effort)


class UrdfArmModel(FixedBaseDynamics, ModelQueries):
    """The arm of a finalized fixed-base plant (systems.plants.urdf_arm
    .MakeUrdfArmPlant) at a state (q, q̇), the end-effector frame named
    `end_effector`; sizes as attributes (num_positions = num_velocities =
    num_reduced = n, task_dim = 3, reduced_speed_indices = 0..n−1). Two
    contexts of its own: one at the state set, one for the queries at a
    given q (kinematics, jacobian_derivatives). Not thread-safe."""

    task_dim = TASK_DIM

    def __init__(self, plant, end_effector):
        self.plant = plant
        n = plant.num_velocities()
        if plant.num_positions() != n:
            raise ValueError(f"UrdfArmModel: the plant has {plant.num_positions()} positions and "
                             f"{n} velocities; a fixed-base arm of revolute and prismatic "
                             f"joints has as many of each")
        self.num_positions = self.num_velocities = self.num_reduced = n
        self.reduced_speed_indices = np.arange(n)
        self.end_effector = plant.GetFrameByName(end_effector)
        self._world = plant.world_frame()
        self.context = plant.CreateDefaultContext()
        self._query_context = plant.CreateDefaultContext()
        self._last_q, self._last = None, None
        self._damping = joint_damping(plant)
        self._S_bar = np.eye(n)
        self._zero = np.zeros(n)
        self._q, self._qdot = np.zeros(n), np.zeros(n)
        self._origin = np.zeros(3)
        self._tip = None
        self._M = None
        self._V_bar_w = np.empty(n)
        # The critical points: each joint's child-link origin (velocity order), then E.
        children = {plant.get_joint(j).velocity_start(): plant.get_joint(j).child_body()
                    for j in plant.GetJointIndices() if plant.get_joint(j).num_velocities()}
        self.critical_frames = [children[k].body_frame() for k in sorted(children)] + \
            [self.end_effector]

    # -- at any q (the query context) ---------------------------------------------------

    def _spatial_jacobian(self, context):
        return self.plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, self.end_effector, self._origin, self._world,
            self._world)

    def _at(self, q):
        """(x, [ω; v] (6×n)) at q, from the query context; the last q's are
        kept, since a control step asks for the same q several times."""
        if self._last_q is None or not np.array_equal(q, self._last_q):
            context = self._query_context
            self.plant.SetPositions(context, q)
            self._last = (self.end_effector.CalcPoseInWorld(context).translation().copy(),
                          self._spatial_jacobian(context))
            self._last_q = np.array(q, dtype=float)
        return self._last

    def kinematics(self, q):
        """(x (3), J (3, n)), new arrays: the main task for EgpmResolver and the objectives."""
        x, J_spatial = self._at(q)
        return x.copy(), J_spatial[3:].copy()

    def critical_points(self, q):
        """(points (k, 3), m; Jacobians (k, 3, n)) at q of `critical_frames`'
        origins (k = n + 1: the controlled joints' child links, then E), for
        the obstacle-distance objective."""
        context = self._query_context
        self.plant.SetPositions(context, q)
        k, n = len(self.critical_frames), self.num_velocities
        points, jacobians = np.empty((k, 3)), np.empty((k, 3, n))
        for i, frame in enumerate(self.critical_frames):
            points[i] = frame.CalcPoseInWorld(context).translation()
            jacobians[i] = self.plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kV, frame, self._origin, self._world, self._world)
        return points, jacobians

    def jacobian_derivatives(self, q):
        """dJ (n, 3, n), dJ[k] = ∂J/∂q_k (exact, module doc)."""
        return jacobian_derivatives_from_spatial(self._at(q)[1])

    # -- state --------------------------------------------------------------------------

    def _forget_task(self):
        self._tip = None

    def _task(self):
        if self._tip is None:
            ctx = self.context
            x = self.end_effector.CalcPoseInWorld(ctx).translation().copy()
            J = self.plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, self.end_effector, self._origin, self._world,
                self._world)
            bias = self.plant.CalcBiasTranslationalAcceleration(
                ctx, JacobianWrtVariable.kV, self.end_effector, self._origin, self._world,
                self._world)
            self._tip = (x, J, bias[:, 0].copy())
        return self._tip

    # -- at the state set last ----------------------------------------------------------

    @property
    def S_bar(self):
        """S̄ = I (n×n)."""
        return self._S_bar

    def calc_end_effector_position(self):
        """x = p_WE (3), m."""
        return self._task()[0]

    def calc_reduced_jacobian(self):
        """J (3×n): ẋ = J q̇."""
        return self._task()[1]

    def calc_reduced_jacobian_bias(self):
        """J̇ q̇ (3), m/s²."""
        return self._task()[2]

    def calc_task_kinematics(self):
        """(x (3), J (3×n), J̇ q̇ (3)) at the state set."""
        return self._task()
