"""The mobile manipulator of seed 000 (Liu and Li, IROS 2006): robot data,
wheel constraints and reduced-coordinate kinematics and dynamics.

The paper gives no numbers; the reference robot is ours (spec
mobile_manipulator.md, "Reference robot") and lives here and in
urdf/mobile_manipulator.urdf, nowhere else. Coordinates (paper Eqs. 14–17):

    ξ = [x_m, y_m, φ_m, φ_L, φ_R],  q_a = [q1, q2, q3],  ζ = [ξ, q_a] ∈ R⁸
    (the MultibodyPlant's positions, in this order; its velocities are ζ̇),
    q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] ∈ R⁵ (independent speeds),  ζ̇ = S̄(ζ) q̇,

    A(ξ) ξ̇ = 0 with
          [ -sinφ   cosφ   0   0   0 ]   lateral velocity of the axle midpoint
      A = [  cosφ   sinφ  -b  -r   0 ]   slip velocity of the left contact
          [  cosφ   sinφ   b   0  -r ]   slip velocity of the right contact

    S(ξ) (5×2): the null space of A, ξ̇ = S [φ̇_L, φ̇_R]ᵀ;  S̄ = blockdiag(S, I3).

Reduced dynamics (the constraint forces Aᵀλ drop out since S̄ᵀ Āᵀ = 0):

    M̄ q̈ + V̄ q̇ + Ḡ = S̄ᵀ B τ = τ,   M̄ = S̄ᵀ M S̄,
    V̄ q̇ = S̄ᵀ (M Ṡ̄ q̇ + C(ζ, ζ̇) ζ̇ + D ζ̇),   Ḡ = −S̄ᵀ τ_g(ζ),

with M, C ζ̇ (bias), τ_g (gravity) and D (joint damping, zero for the
reference robot) from the plant. The end-effector task is its position
x = p_WE (3); J = ∂ẋ/∂q̇ = J_ζ S̄ (3×5), J_ζ the plant's translational
Jacobian of frame E with respect to ζ̇.

Plain functions take φ (or ζ) and the wheel data; the per-call kernels are
compiled with numba. `MobileManipulatorModel` holds a plant and its own
context for the quantities that need the model.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from systems.model_error import AddModelsWithError
from systems.rigid_body_tree import joint_damping
from systems.small_linalg import matmul_into

URDF_PATH = Path(__file__).resolve().parent.parent / "urdf" / "mobile_manipulator.urdf"

# Layout of ζ (positions) and of the plant's velocities ζ̇.
NUM_POSITIONS = 8
NUM_REDUCED = 5  # q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3]
BASE = slice(0, 3)  # x_m, y_m, φ_m
PHI = 2  # φ_m
WHEELS = slice(3, 5)  # φ_L, φ_R
ARM = slice(5, 8)  # q1, q2, q3
XI = slice(0, 5)  # ξ

WHEEL_NAMES = ("left", "right", "castor")
ARM_JOINT_NAMES = ("arm_joint1", "arm_joint2", "arm_joint3")
# The arm's links (column, upper arm, forearm): the scaled links of a ModelError.
ARM_LINK_NAMES = ("link1", "link2", "link3")
WHEEL_JOINT_NAMES = ("left_wheel_joint", "right_wheel_joint")
BASE_JOINT_NAME = "base"
END_EFFECTOR_FRAME = "end_effector"
PLATFORM_BODY = "platform"

# A castor closer than this to the line through the two wheel contacts makes
# the support triangle degenerate (m): the three normal forces are then not
# determined by the three equations of the out-of-plane wrench.
MIN_SUPPORT_HEIGHT = 1e-3


class RobotDataError(ValueError):
    """Robot data that cannot describe a robot; one line naming the field.

    Attributes: field (the field's name) and detail (the rest of the line).
    """

    def __init__(self, field_name, detail):
        super().__init__(f"field '{field_name}' {detail}")
        self.field = field_name
        self.detail = detail


@dataclass(frozen=True)
class MobileManipulatorParameters:
    """The robot's data, SI units, frame P as in the module docstring.

    The fields the constraint and support-force math use are wheel_radius,
    half_track, castor_position and gravity; the rest documents the reference
    robot (the URDF carries it to the plant, a test checks they agree) and the
    limits used by planners and saturation (a continuous plant enforces the
    effort limits only).
    """

    # Driving-wheel radius r (m).
    wheel_radius: float = 0.10
    # Half track b (m): wheel centres at (0, ±b, r) in P, left at +y.
    half_track: float = 0.25
    # Castor contact (x, y) in P (m): a massless frictionless point support.
    castor_position: tuple = (-0.45, 0.0)
    # g (m/s²), world z up; must be the plant's gravity.
    gravity: float = 9.81
    # Platform: mass (kg), centre of mass in P (m), box size (m).
    platform_mass: float = 40.0
    platform_com: tuple = (-0.15, 0.0, 0.25)
    platform_size: tuple = (0.70, 0.50, 0.20)
    # Each driving wheel: mass (kg) and width (m) of a solid disc.
    wheel_mass: float = 1.0
    wheel_width: float = 0.04
    # Arm joint 1 (yaw, about z) in P (m).
    arm_base: tuple = (0.10, 0.0, 0.35)
    # Column (along z), upper arm and forearm (along x at q = 0): length (m), mass (kg).
    link_lengths: tuple = (0.25, 0.45, 0.40)
    link_masses: tuple = (4.0, 3.0, 2.0)
    # Column radius (m), solid cylinder; the upper arm and forearm are slender rods.
    column_radius: float = 0.05
    # Arm joint limits q_im, q_iM (rad).
    arm_lower_limits: tuple = (-math.pi, -math.pi / 2, -2.6)
    arm_upper_limits: tuple = (math.pi, math.pi / 2, 2.6)
    # Speed limits |q̇_j| for q̇ = [φ̇_L, φ̇_R, q̇1, q̇2, q̇3] (rad/s).
    speed_limits: tuple = (10.0, 10.0, 2.0, 2.0, 2.0)
    # Effort limits |τ_j| for τ = [τ_L, τ_R, τ_1, τ_2, τ_3] (N m).
    effort_limits: tuple = (30.0, 30.0, 80.0, 60.0, 30.0)
    # The URDF that describes this robot to the plant.
    urdf_path: str = field(default=str(URDF_PATH))

    def validate(self):
        """Raises RobotDataError (one line naming the field) for data that
        cannot describe the robot; returns self."""
        for name in ("wheel_radius", "half_track", "gravity"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise RobotDataError(name, f"must be positive, got {value}")
        c = self.castor_position
        if len(c) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in c):
            raise RobotDataError("castor_position", f"must be 2 finite numbers (x, y) in P, got {c}")
        height = support_triangle_height(self.contact_points)
        if height < MIN_SUPPORT_HEIGHT:
            raise RobotDataError(
                "castor_position", f"{tuple(c)} makes a degenerate support polygon: it is "
                f"{height:.2g} m from the wheel axle (collinear contacts; need ≥ {MIN_SUPPORT_HEIGHT:g} m)")
        return self

    @property
    def contact_points(self):
        """Ground contacts [left, right, castor] as (x, y) in P (3, 2), m."""
        b = self.half_track
        return np.array([[0.0, b], [0.0, -b], [float(self.castor_position[0]),
                                                float(self.castor_position[1])]])

    @property
    def total_mass(self):
        return self.platform_mass + 2 * self.wheel_mass + sum(self.link_masses)

    def check_against_plant(self, plant):
        """Raises RobotDataError if the plant's wheel joints are not at
        (0, ±b, r) in P or its gravity is not −g ẑ."""
        r, b = self.wheel_radius, self.half_track
        for name, sign in zip(WHEEL_JOINT_NAMES, (1.0, -1.0)):
            p = plant.GetJointByName(name).frame_on_parent().GetFixedPoseInBodyFrame().translation()
            if not np.allclose(p, [0.0, sign * b, r], atol=1e-9):
                field_name = "wheel_radius" if abs(p[2] - r) > 1e-9 else "half_track"
                raise RobotDataError(
                    field_name, f"disagrees with the URDF: {name} is at {np.round(p, 6).tolist()} "
                    f"in P, expected [0, {sign * b:g}, {r:g}]")
        g = plant.gravity_field().gravity_vector()
        if not np.allclose(g, [0.0, 0.0, -self.gravity], atol=1e-12):
            raise RobotDataError("gravity", f"= {self.gravity} disagrees with the plant's {g.tolist()}")


REFERENCE_ROBOT = MobileManipulatorParameters()


def support_triangle_height(contacts):
    """Distance (m) from the third contact to the line through the first two
    (twice the triangle's area over its base); 0 for collinear contacts."""
    p0, p1, p2 = np.asarray(contacts, dtype=float)
    base = p1 - p0
    length = math.hypot(base[0], base[1])
    if length == 0.0:
        return 0.0
    d = p2 - p0
    return abs(base[0] * d[1] - base[1] * d[0]) / length


def AddMobileManipulator(plant, params=REFERENCE_ROBOT, model_error=None):
    """Parses the robot's URDF into `plant` (before Finalize) and returns its
    model instance.

    model_error: an optional systems.model_error.ModelError for this plant
    only (scale factors for ARM_LINK_NAMES, the payload at the end effector);
    None parses the URDF as it is.

    A continuous plant cannot enforce joint position limits (Drake warns
    at Finalize); for such a plant the arm's position limits are removed
    from the joints. They stay in the URDF and in `params` for the planners.
    """
    params.validate()
    (instance,) = AddModelsWithError(plant, params.urdf_path, ARM_LINK_NAMES, END_EFFECTOR_FRAME,
                                     model_error)
    if plant.time_step() == 0.0:
        for name in ARM_JOINT_NAMES:
            plant.GetJointByName(name, instance).set_position_limits([-np.inf], [np.inf])
    return instance


def MakeMobileManipulatorPlant(params=REFERENCE_ROBOT, model_error=None):
    """A finalized continuous-time MultibodyPlant of the robot alone (for
    systems and functions that keep their own plant and context), with an
    optional ModelError (`AddMobileManipulator`)."""
    plant = MultibodyPlant(time_step=0.0)
    AddMobileManipulator(plant, params, model_error)
    plant.Finalize()
    params.check_against_plant(plant)
    return plant


# --- Wheel constraints (plain functions) --------------------------------------------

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


def constraint_matrix(xi, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """A(ξ) (3×5); only φ_m = ξ[2] matters."""
    A = np.empty((3, 5))
    fill_constraint_matrix(float(xi[PHI]), r, b, A)
    return A


def kinematic_matrix(xi, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """S(ξ) (5×2): ξ̇ = S [φ̇_L, φ̇_R]ᵀ, A S = 0."""
    c, s = math.cos(xi[PHI]), math.sin(xi[PHI])
    h = 0.5 * r
    return np.array([[h * c, h * c], [h * s, h * s], [-r / (2 * b), r / (2 * b)],
                     [1.0, 0.0], [0.0, 1.0]])


@njit(cache=True)
def fill_reduced_velocity_matrix(phi, r, b, S_bar):
    """Writes S̄(ζ) = blockdiag(S(ξ), I3) into S_bar (8, 5)."""
    S_bar[:, :] = 0.0
    h = 0.5 * r
    c, s = math.cos(phi), math.sin(phi)
    S_bar[0, 0] = S_bar[0, 1] = h * c
    S_bar[1, 0] = S_bar[1, 1] = h * s
    S_bar[2, 0] = -r / (2.0 * b)
    S_bar[2, 1] = r / (2.0 * b)
    for i in range(5):
        S_bar[3 + i, i] = 1.0


@njit(cache=True)
def reduced_velocity_bias(phi, qdot, r, b, out):
    """out (8) = Ṡ̄(ζ, q̇) q̇: only the platform's translation has one,
    φ̇ (r/2)(φ̇_L + φ̇_R) [−sinφ, cosφ]."""
    out[:] = 0.0
    w = r / (2.0 * b) * (qdot[1] - qdot[0])
    v = 0.5 * r * (qdot[0] + qdot[1])
    out[0] = -math.sin(phi) * w * v
    out[1] = math.cos(phi) * w * v


def reduced_velocity_matrix(zeta, r=REFERENCE_ROBOT.wheel_radius, b=REFERENCE_ROBOT.half_track):
    """S̄(ζ) (8×5): ζ̇ = S̄ q̇."""
    S_bar = np.empty((NUM_POSITIONS, NUM_REDUCED))
    fill_reduced_velocity_matrix(float(zeta[PHI]), r, b, S_bar)
    return S_bar


@njit(cache=True)
def reduce_dynamics(M, bias, gravity, damping, S_bar, Sd_qdot, v, M_bar, V_bar_qdot, G_bar):
    """M̄ = S̄ᵀ M S̄ (5, 5), V̄ q̇ = S̄ᵀ (M Ṡ̄q̇ + C v + D v) (5), Ḡ = −S̄ᵀ τ_g (5).

    Args:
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
def arm_on_base_kinematics(zeta, geometry, x, J):
    """End-effector position x (3) and reduced Jacobian J = ∂ẋ/∂q̇ (3×5) in
    closed form, for a differential-drive base carrying a yaw–pitch–pitch arm
    (the reference robot's structure).

    geometry = [a_x, a_z, h1, l2, l3, r, b]: arm joint 1 at (a_x, 0, a_z) in P,
    column h1 along z, upper arm l2 and forearm l3 along x at q = 0, wheel
    radius r, half track b. With ψ = φ + q1, ρ = l2 cos q2 + l3 cos(q2 + q3):
    x = [x_m + a_x cos φ + ρ cos ψ, y_m + a_x sin φ + ρ sin ψ,
         a_z + h1 + l2 sin q2 + l3 sin(q2 + q3)].
    """
    a_x, a_z, h1, l2, l3, r, b = geometry[0], geometry[1], geometry[2], geometry[3], \
        geometry[4], geometry[5], geometry[6]
    phi, q1, q2, q3 = zeta[2], zeta[5], zeta[6], zeta[7]
    psi = phi + q1
    c, s, cp, sp = math.cos(phi), math.sin(phi), math.cos(psi), math.sin(psi)
    s2, c23, s23 = math.sin(q2), math.cos(q2 + q3), math.sin(q2 + q3)
    rho = l2 * math.cos(q2) + l3 * c23
    sigma = l2 * s2 + l3 * s23  # −∂ρ/∂q2
    x[0] = zeta[0] + a_x * c + rho * cp
    x[1] = zeta[1] + a_x * s + rho * sp
    x[2] = a_z + h1 + sigma
    v, w = 0.5 * r, 0.5 * r / b  # platform speed and yaw rate per wheel rate
    # ∂x/∂φ (with the arm's yaw ψ = φ + q1 following the platform)
    dx_dphi = -a_x * s - rho * sp
    dy_dphi = a_x * c + rho * cp
    J[0, 0], J[1, 0], J[2, 0] = v * c - w * dx_dphi, v * s - w * dy_dphi, 0.0
    J[0, 1], J[1, 1], J[2, 1] = v * c + w * dx_dphi, v * s + w * dy_dphi, 0.0
    J[0, 2], J[1, 2], J[2, 2] = -rho * sp, rho * cp, 0.0
    J[0, 3], J[1, 3], J[2, 3] = -sigma * cp, -sigma * sp, rho
    J[0, 4], J[1, 4], J[2, 4] = -l3 * s23 * cp, -l3 * s23 * sp, l3 * c23


class ClosedFormKinematics:
    """ζ → (x, J) of the end effector by `arm_on_base_kinematics` (a few µs,
    against about 10 µs from the plant), for the controllers' hot paths. It
    is tested against the plant's kinematics for the reference robot."""

    def __init__(self, params=REFERENCE_ROBOT):
        if params.arm_base[1] != 0.0:
            raise RobotDataError("arm_base", "must lie on the platform's x-z plane for the "
                                 "closed-form kinematics")
        self._geometry = np.array([params.arm_base[0], params.arm_base[2], *params.link_lengths,
                                   params.wheel_radius, params.half_track])

    def __call__(self, zeta):
        x, J = np.empty(3), np.empty((3, NUM_REDUCED))
        arm_on_base_kinematics(np.ascontiguousarray(zeta, dtype=float), self._geometry, x, J)
        return x, J

    def jacobian_derivatives(self, zeta):
        """dJ (5, 3, 5), dJ[k] = ∂J/∂q_k: the derivative of J along ζ̇ = S̄ e_k."""
        dJ = np.empty((NUM_REDUCED, 3, NUM_REDUCED))
        arm_on_base_jacobian_derivatives(np.ascontiguousarray(zeta, dtype=float),
                                         self._geometry, dJ)
        return dJ


@njit(cache=True)
def arm_on_base_jacobian_derivatives(zeta, geometry, dJ, step=1e-6):
    """dJ[k] = ∂J/∂q_k by central differences of `arm_on_base_kinematics`
    along ζ̇ = S̄ e_k (error ≈ 1e-10 relative), in compiled code."""
    r, b = geometry[5], geometry[6]
    x = np.empty(3)
    Jp = np.empty((3, NUM_REDUCED))
    Jm = np.empty((3, NUM_REDUCED))
    S = np.zeros((NUM_POSITIONS, NUM_REDUCED))
    fill_reduced_velocity_matrix(zeta[PHI], r, b, S)
    zp = np.empty(NUM_POSITIONS)
    zm = np.empty(NUM_POSITIONS)
    for k in range(NUM_REDUCED):
        for i in range(NUM_POSITIONS):
            zp[i] = zeta[i] + step * S[i, k]
            zm[i] = zeta[i] - step * S[i, k]
        arm_on_base_kinematics(zp, geometry, x, Jp)
        arm_on_base_kinematics(zm, geometry, x, Jm)
        for a in range(3):
            for j in range(NUM_REDUCED):
                dJ[k, a, j] = (Jp[a, j] - Jm[a, j]) / (2.0 * step)


@njit(cache=True)
def arm_on_base_centre_of_mass(zeta, masses, points, out_com, out_jacobian):
    """The robot's centre of mass p_PoCm in P (3) and ∂p_PoCm/∂q (3×5), in
    closed form for the reference robot's structure: fixed bodies (platform,
    wheels, column — on the yaw axis) and two links (upper arm, forearm) with
    their centres at mid-length.

    masses = [m_fixed, m_2, m_3]; points = [fixed centre x, y, z (of the fixed
    bodies together), shoulder x, z (in P), l2, l3].
    """
    m0, m2, m3 = masses[0], masses[1], masses[2]
    cx, cy, cz, sx, sz, l2, l3 = points[0], points[1], points[2], points[3], points[4], \
        points[5], points[6]
    q1, q2, q3 = zeta[5], zeta[6], zeta[7]
    c1, s1 = math.cos(q1), math.sin(q1)
    c2, s2, c23, s23 = math.cos(q2), math.sin(q2), math.cos(q2 + q3), math.sin(q2 + q3)
    M = m0 + m2 + m3
    # Horizontal reach ρ and height ζ of the two link centres from the shoulder.
    rho2, h2 = 0.5 * l2 * c2, 0.5 * l2 * s2
    rho3, h3 = l2 * c2 + 0.5 * l3 * c23, l2 * s2 + 0.5 * l3 * s23
    rho = (m2 * rho2 + m3 * rho3) / M  # mass-weighted, per unit of total mass
    h = (m2 * h2 + m3 * h3) / M
    m_arm = (m2 + m3) / M
    out_com[0] = (m0 * cx) / M + m_arm * sx + rho * c1
    out_com[1] = (m0 * cy) / M + rho * s1
    out_com[2] = (m0 * cz) / M + m_arm * sz + h
    # ∂ρ/∂q2 = −h (each link: d(l cos)/dq = −l sin), ∂h/∂q2 = ρ; only the forearm
    # moves with q3.
    drho3 = -(m3 * 0.5 * l3 * s23) / M
    dh3 = (m3 * 0.5 * l3 * c23) / M
    for a in range(3):
        out_jacobian[a, 0] = 0.0  # wheel rotations do not move Cm in P
        out_jacobian[a, 1] = 0.0
    out_jacobian[0, 2], out_jacobian[1, 2], out_jacobian[2, 2] = -rho * s1, rho * c1, 0.0
    out_jacobian[0, 3], out_jacobian[1, 3], out_jacobian[2, 3] = -h * c1, -h * s1, rho
    out_jacobian[0, 4], out_jacobian[1, 4], out_jacobian[2, 4] = drho3 * c1, drho3 * s1, dh3


class ClosedFormCentreOfMass:
    """ζ → (p_PoCm (3), ∂p_PoCm/∂q (3×5)) by `arm_on_base_centre_of_mass`, for
    the controllers' hot paths; tested against the plant for the reference robot."""

    def __init__(self, params=REFERENCE_ROBOT):
        r, (h1, l2, l3) = params.wheel_radius, params.link_lengths
        m_col = params.link_masses[0]
        fixed = [(params.platform_mass, np.array(params.platform_com)),
                 (2 * params.wheel_mass, np.array([0.0, 0.0, r])),
                 (m_col, np.array(params.arm_base) + [0.0, 0.0, 0.5 * h1])]
        m0 = sum(m for m, _ in fixed)
        centre = sum(m * p for m, p in fixed) / m0
        self.mass = m0 + params.link_masses[1] + params.link_masses[2]
        self._masses = np.array([m0, params.link_masses[1], params.link_masses[2]])
        self._points = np.array([*centre, params.arm_base[0], params.arm_base[2] + h1, l2, l3])

    def __call__(self, zeta):
        com, jacobian = np.empty(3), np.empty((3, NUM_REDUCED))
        arm_on_base_centre_of_mass(np.ascontiguousarray(zeta, dtype=float), self._masses,
                                   self._points, com, jacobian)
        return com, jacobian


class MobileManipulatorModel:
    """The robot's plant with its own context: end-effector kinematics, the
    reduced Jacobian and the reduced dynamics at a given ζ (and q̇).

    Args:
        params: the robot's data (validated).
        plant: a finalized plant of the robot alone (default: a new one from
            params.urdf_path). Its context is private to this object.

    Every method sets the private context's state; they are not thread-safe.
    """

    def __init__(self, params=REFERENCE_ROBOT, plant=None):
        params.validate()
        self.params = params
        self.plant = plant if plant is not None else MakeMobileManipulatorPlant(params)
        if self.plant.num_positions() != NUM_POSITIONS or self.plant.num_velocities() != NUM_POSITIONS:
            raise RobotDataError("urdf_path", f"gives a plant with {self.plant.num_positions()} "
                                 f"positions, expected ζ ∈ R^{NUM_POSITIONS}")
        self.context = self.plant.CreateDefaultContext()
        self._E = self.plant.GetFrameByName(END_EFFECTOR_FRAME)
        self._W = self.plant.world_frame()
        self._P = self.plant.GetBodyByName(PLATFORM_BODY).body_frame()
        self._damping = joint_damping(self.plant)
        self._r = float(params.wheel_radius)
        self._b = float(params.half_track)
        self._zero3 = np.zeros(3)
        self._x = np.zeros(2 * NUM_POSITIONS)
        self._S_bar = np.empty((NUM_POSITIONS, NUM_REDUCED))
        self._Sd_qdot = np.empty(NUM_POSITIONS)

    # -- state ------------------------------------------------------------------------

    def _set(self, zeta, qdot=None):
        """Sets ζ and ζ̇ = S̄ q̇ (or 0) in the private context; fills S̄."""
        x = self._x
        x[:NUM_POSITIONS] = zeta
        fill_reduced_velocity_matrix(float(zeta[PHI]), self._r, self._b, self._S_bar)
        if qdot is None:
            x[NUM_POSITIONS:] = 0.0
        else:
            x[NUM_POSITIONS:] = self._S_bar @ qdot
        self.plant.SetPositionsAndVelocities(self.context, x)
        return x[NUM_POSITIONS:]

    def reduced_velocity_matrix(self, zeta):
        """S̄(ζ) (8×5)."""
        return reduced_velocity_matrix(zeta, self._r, self._b)

    def zeta_dot(self, zeta, qdot):
        """ζ̇ = S̄(ζ) q̇ (8)."""
        return self.reduced_velocity_matrix(zeta) @ qdot

    # -- kinematics ---------------------------------------------------------------------

    def end_effector_position(self, zeta):
        """x = p_WE (3), m."""
        self._set(zeta)
        return self._E.CalcPoseInWorld(self.context).translation()

    def reduced_jacobian(self, zeta):
        """J = J_ζ S̄ (3×5): ẋ = J q̇."""
        self._set(zeta)
        J_zeta = self.plant.CalcJacobianTranslationalVelocity(
            self.context, JacobianWrtVariable.kV, self._E, self._zero3, self._W, self._W)
        return J_zeta @ self._S_bar

    def reduced_jacobian_bias(self, zeta, qdot):
        """J̇ q̇ (3), m/s²: ẍ = J q̈ + J̇ q̇, with J̇ q̇ = J̇_ζ ζ̇ + J_ζ Ṡ̄ q̇."""
        self._set(zeta, qdot)
        J_zeta = self.plant.CalcJacobianTranslationalVelocity(
            self.context, JacobianWrtVariable.kV, self._E, self._zero3, self._W, self._W)
        bias = self.plant.CalcBiasTranslationalAcceleration(
            self.context, JacobianWrtVariable.kV, self._E, self._zero3, self._W, self._W)
        reduced_velocity_bias(float(zeta[PHI]), qdot, self._r, self._b, self._Sd_qdot)
        return bias[:, 0] + J_zeta @ self._Sd_qdot

    def centre_of_mass_in_platform(self, zeta):
        """The whole robot's centre of mass p_PoCm in P (3), m."""
        self._set(zeta)
        p_WCm = self.plant.CalcCenterOfMassPositionInWorld(self.context)
        return self._P.CalcPoseInWorld(self.context).inverse() @ p_WCm

    def centre_of_mass_and_jacobian_in_platform(self, zeta):
        """(p_PoCm (3), ∂p_PoCm/∂q (3×5)) with one setting of the context."""
        self._set(zeta)
        p_WCm = self.plant.CalcCenterOfMassPositionInWorld(self.context)
        J = self.plant.CalcJacobianCenterOfMassTranslationalVelocity(
            self.context, JacobianWrtVariable.kV, self._P, self._P)
        return (self._P.CalcPoseInWorld(self.context).inverse() @ p_WCm,
                np.ascontiguousarray(J[:, 3:]))

    def centre_of_mass_jacobian_in_platform(self, zeta):
        """∂p_PoCm/∂q (3×5), expressed in P (the wheel columns are zero: the
        wheels are symmetric discs)."""
        self._set(zeta)
        J = self.plant.CalcJacobianCenterOfMassTranslationalVelocity(
            self.context, JacobianWrtVariable.kV, self._P, self._P)
        # Velocity of Cm measured in P: the platform's own motion (the first
        # three columns) does not move Cm in P; the joints' columns do.
        return np.ascontiguousarray(J[:, 3:])

    # -- dynamics -----------------------------------------------------------------------

    def reduced_dynamics(self, zeta, qdot):
        """(M̄ (5×5), V̄ q̇ (5), Ḡ (5)) at ζ and q̇: M̄ q̈ + V̄ q̇ + Ḡ = τ."""
        v = self._set(zeta, qdot)
        plant, ctx = self.plant, self.context
        M = plant.CalcMassMatrix(ctx)
        bias = plant.CalcBiasTerm(ctx)
        gravity = plant.CalcGravityGeneralizedForces(ctx)
        reduced_velocity_bias(float(zeta[PHI]), qdot, self._r, self._b, self._Sd_qdot)
        M_bar = np.empty((NUM_REDUCED, NUM_REDUCED))
        V_bar_qdot = np.empty(NUM_REDUCED)
        G_bar = np.empty(NUM_REDUCED)
        reduce_dynamics(M, bias, gravity, self._damping, self._S_bar, self._Sd_qdot,
                        np.ascontiguousarray(v), M_bar, V_bar_qdot, G_bar)
        return M_bar, V_bar_qdot, G_bar
