"""The roles a builder wires, and the ports a system must have to fill one.

A builder (diagrams.builders.planar.BuildPlanarDiagram,
diagrams.builders.mobile_control.BuildMobileControlDiagram,
diagrams.builders.planar_task_space.BuildPlanarTaskSpaceDiagram) takes, beside the
scenario, an optional system for each role; `check_role` refuses one whose
ports do not fit, with one line naming the role, the port and the size.

Sizes are sums of products of the robot's and scenario's symbols
(`role_sizes` of each builder):

- planar arm: n joints (4 for the paper's arm; `arm.num_links`), m rows of
  the main task, k task rows in all, p model parameters (5 n − 2 = 18 with
  the paper's regressor, 4 n − 2 with the tree's: diagrams.configs.planar.num_parameters);
- mobile manipulator: nx = 2 nζ plant state entries (16), n reduced speeds
  (5), m end-effector rows (3), n_s secondary objectives (n − m = 2),
  n_c support forces (3); with controller !MultiPriority also k = m + n_s
  task rows and p base parameters of the reduced dynamics;
- planar arm under seed 000's methods: the mobile symbols with nx = 2 n,
  m = 2, n_s = n − 2 (n_c = 3, the objectives' unconnected support_forces).

Every input port of a role is connected by the builder (but support_forces on
the planar arm, which has none), so a system with an input the role does not
list is refused too (Drake needs each input connected). Outputs beyond the
role's are fine; the optional outputs listed are logged (results keys of the
same name) when the system has them.
"""

import dataclasses as dc

from pydrake.systems.framework import PortDataType, System


class RoleError(ValueError):
    """A system that cannot fill a role; the message names role, port and size."""


@dc.dataclass(frozen=True)
class Role:
    """The ports a role's system must have: (name, size) pairs, the size a
    sum of products of symbols and integers written with "+" and "·" (e.g.
    "m·n", "2·n", "5·n+n·n")."""

    name: str
    # What the system does, one line for the README's table.
    what: str
    inputs: tuple = ()
    outputs: tuple = ()
    # Logged when present (size checked when present).
    optional_outputs: tuple = ()


def port_size(size, sizes):
    """The number of entries of a size written as in Role ("m·n", "5·n+n·n")
    for the symbols in `sizes` (dict symbol → int)."""
    total = 0
    for term in size.split("+"):
        product = 1
        for factor in term.split("·"):
            product *= int(factor) if factor.isdigit() else sizes[factor]
        total += product
    return total


def check_role(role, system, sizes):
    """Raises RoleError (one line) unless `system` is a Drake System whose
    vector ports fit `role` for the symbols in `sizes`: every input and
    output the role lists, of the expected size, and no other input."""
    if not isinstance(system, System):
        raise RoleError(f"{role.name}: expected a pydrake System, got {type(system).__name__}")
    needs = ", ".join(name for name, _ in role.inputs) or "none"
    for kind, ports, has, get in (
            ("input", role.inputs, system.HasInputPort, system.GetInputPort),
            ("output", role.outputs, system.HasOutputPort, system.GetOutputPort)):
        listed = ", ".join(name for name, _ in ports)
        for name, size in ports:
            if not has(name):
                raise RoleError(f"{role.name}: no {kind} port {name!r} (needs {listed})")
            _check_size(role, kind, get(name), port_size(size, sizes))
    for name, size in role.optional_outputs:
        if system.HasOutputPort(name):
            _check_size(role, "output", system.GetOutputPort(name), port_size(size, sizes))
    known = {name for name, _ in role.inputs}
    for i in range(system.num_input_ports()):
        name = system.get_input_port(i).get_name()
        if name not in known:
            raise RoleError(f"{role.name}: input port {name!r} is not one the builder connects "
                            f"(inputs: {needs})")


def present_outputs(role, system):
    """{name: output port} of the role's optional outputs the system has, in
    the role's order (what a builder logs)."""
    return {name: system.GetOutputPort(name) for name, _ in role.optional_outputs
            if system.HasOutputPort(name)}


def _check_size(role, kind, port, expected):
    if port.get_data_type() != PortDataType.kVectorValued:
        raise RoleError(f"{role.name}: {kind} port {port.get_name()!r} is abstract-valued, "
                        f"expected a vector of size {expected}")
    if port.size() != expected:
        raise RoleError(f"{role.name}: {kind} port {port.get_name()!r} has size {port.size()}, "
                        f"expected {expected}")


_TASK_REFERENCES = (("references", "3·k"),)  # [x_d; ẋ_d; ẍ_d], stacked tasks
# [q̇_r; q̈_r; x − x_d; J_1 row-major] (systems.resolvers.multipriority_resolver.resolution_layout)
_RESOLUTION = (("resolution", "2·n+k+m·n"),)

# The planar arm's diagram (diagrams.builders.planar.BuildPlanarDiagram).
PLANAR_ROLES = {role.name: role for role in (
    Role("trajectory", "desired tasks [x_d; ẋ_d; ẍ_d], stacked (m, rad)",
         outputs=_TASK_REFERENCES),
    Role("resolver", "reference joint speeds q̇_r, q̈_r, the task errors and J_1, in one "
         "vector",
         inputs=(("plant_state", "2·n"), *_TASK_REFERENCES),
         outputs=_RESOLUTION),
    Role("controller", "joint torques (N m)",
         inputs=(("plant_state", "2·n"), *_RESOLUTION),
         outputs=(("actuation", "n"),),
         optional_outputs=(("lyapunov", "1"), ("a_hat", "p"))),
)}

_PATH = (("x_d", "m"), ("xdot_d", "m"), ("xddot_d", "m"))
_PATH_REFERENCES = (("references", "3·m"),)
_MOBILE_COMMON = (
    Role("trajectory", "desired end-effector path [p_d; ṗ_d; p̈_d] (m, m/s, m/s²) and its parts",
         outputs=(*_PATH_REFERENCES, *_PATH)),
    Role("objectives", "secondary objectives w, ∂w/∂q (row-major), safety margins u ∈ [0, 1]",
         inputs=(("plant_state", "nx"), ("support_forces", "n_c")),
         outputs=(("objectives", "n_s"), ("objective_gradients", "n_s·n"),
                  ("safety_margins", "n_s"))),
)

# The mobile manipulator's diagram with controller: !Rannc (EGPM + planner + RANNC).
# The resolver reads the trajectory's references, the controller the resolver's
# extended_task; x_d, ẋ_d (the task error), x_E, x_Ed (logged) and J_E (the loop
# margin check) are read by the builder.
_EXTENDED_TASK = (("extended_task", "5·n+n·n"),)
MOBILE_ROLES = {role.name: role for role in (
    *_MOBILE_COMMON,
    Role("planner", "self-motion velocities q̇_s, one row of n per objective (rad/s)",
         inputs=(("safety_margins", "n_s"), ("objective_gradients", "n_s·n"),
                 ("joint_speeds", "n")),
         outputs=(("self_motion_velocities", "n_s·n"),),
         optional_outputs=(("rule_activations", "5·n_s"),)),
    Role("resolver", "extended task [x_E; ẋ_E; x_Ed; ẋ_Ed; ẍ_Ed; J_E] (J_E row-major)",
         inputs=(("plant_state", "nx"), ("references", "3·m"),
                 ("self_motion_velocities", "n_s·n"), ("objective_gradients", "n_s·n")),
         outputs=(*_EXTENDED_TASK, ("x_E", "n"), ("x_Ed", "n"), ("J_E", "n·n")),
         optional_outputs=(("null_basis", "n_s·n"),)),
    Role("controller", "wheel and arm torques (N m)",
         inputs=(("plant_state", "nx"), *_EXTENDED_TASK),
         outputs=(("actuation", "n"),),
         optional_outputs=(("network_output", "n"), ("adaptation_gain", "n"),
                           ("weight_norm", "1"))),
)}

# The mobile manipulator's diagram with controller: !DlsGpm (no planner, no resolver).
DLS_GPM_ROLES = {role.name: role for role in (
    *_MOBILE_COMMON,
    Role("controller", "wheel and arm torques (N m)",
         inputs=(("plant_state", "nx"), *_PATH_REFERENCES, ("objective_gradient", "n")),
         outputs=(("actuation", "n"),),
         optional_outputs=(("qdot_dls", "n"), ("damping_factor", "1"),
                           ("task_error_integral", "m"))),
)}


# Seed 000's methods on the planar arm (diagrams.builders.planar_task_space), the
# mobile roles with the arm's sizes (nx = 2 n, m = 2, n_s = n − 2; the
# objectives' support_forces input, n_c = 3, is left unconnected: the arm has
# no support forces) and the outputs that diagram logs.
PLANAR_TASK_SPACE_ROLES = {
    **MOBILE_ROLES,
    "planner": dc.replace(MOBILE_ROLES["planner"], optional_outputs=()),
    "resolver": dc.replace(MOBILE_ROLES["resolver"], optional_outputs=()),
    "controller": dc.replace(MOBILE_ROLES["controller"], what="joint torques (N m)",
                             optional_outputs=(("network_output", "n"), ("filtered_error", "n"),
                                               ("adaptation_gain", "n"), ("weight_norm", "1"))),
}
PLANAR_DLS_GPM_ROLES = {
    **DLS_GPM_ROLES,
    "controller": dc.replace(DLS_GPM_ROLES["controller"], what="joint torques (N m)",
                             optional_outputs=(("qdot_dls", "n"), ("damping_factor", "1"),
                                               ("sigma_min", "1"),
                                               ("null_space_velocity_error", "n"),
                                               ("task_error_integral", "m"))),
}

# The hierarchical QP's diagrams (!HierarchicalQp on either robot; no planner,
# no resolver): the controller reads the objectives' gradients; on the mobile
# robot it also logs the support forces it predicts.
HIERARCHICAL_QP_ROLES = {role.name: role for role in (
    *_MOBILE_COMMON,
    Role("controller", "wheel and arm torques (N m)",
         inputs=(("plant_state", "nx"), *_PATH_REFERENCES, ("objective_gradients", "n_s·n")),
         outputs=(("actuation", "n"),),
         optional_outputs=(("qddot", "n"), ("qp_relaxation", "2"),
                           ("predicted_support_forces", "n_c"))),
)}
PLANAR_HIERARCHICAL_QP_ROLES = {
    **HIERARCHICAL_QP_ROLES,
    "controller": dc.replace(HIERARCHICAL_QP_ROLES["controller"], what="joint torques (N m)",
                             optional_outputs=(("qddot", "n"), ("qp_relaxation", "2"))),
}

# The mobile manipulator's diagram with controller: !MultiPriority (seed 001's
# resolver and Theorems 1, 2 in the reduced speeds; k = m + n_s task rows, p base
# parameters of the reduced dynamics).
MOBILE_MULTIPRIORITY_ROLES = {role.name: role for role in (
    *_MOBILE_COMMON,
    Role("resolver", "reference speeds q̇_r, q̈_r of the end effector and the objective rows, "
         "the task errors and J_1, in one vector",
         inputs=(("plant_state", "nx"), *_TASK_REFERENCES),
         outputs=_RESOLUTION),
    Role("controller", "wheel and arm torques (N m)",
         inputs=(("plant_state", "nx"), *_RESOLUTION),
         outputs=(("actuation", "n"),),
         optional_outputs=(("lyapunov", "1"), ("a_hat", "p"))),
)}


def role_table(roles, title):
    """The roles as markdown rows (role | inputs | outputs), as in the README."""
    def ports(pairs):
        return ", ".join(f"`{name}` ({size})" for name, size in pairs) or "—"
    rows = [f"| {title} | inputs | outputs (optional, logged if present) |", "|---|---|---|"]
    for role in roles.values():
        optional = f"; ({ports(role.optional_outputs)})" if role.optional_outputs else ""
        rows.append(f"| `{role.name}`: {role.what} | {ports(role.inputs)} | "
                    f"{ports(role.outputs)}{optional} |")
    return rows
