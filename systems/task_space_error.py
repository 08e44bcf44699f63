"""End-effector tracking error (mobile manipulator or planar arm), for logging.

    e_x = x − x_d,   ė_x = ẋ − ẋ_d = J(ζ) q̇ − ẋ_d

with x and J from the robot's kinematics (ζ → (x, J): the closed form, tested
against the plant, costs about 1 µs; a MobileManipulatorModel's plant context
about 10). The metrics read the position error at every control step.
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from systems.cached_outputs import DeclareCachedOutputs


class TaskSpaceError(LeafSystem):
    """Position and velocity error of the end effector, and its position.

    Args:
        kinematics: ζ → (x (m), J (m, n)), e.g. mobile_manipulator.ClosedFormKinematics.
        num_positions, num_velocities: sizes of ζ and ζ̇ in the plant state.
        reduced_speed_indices: q̇ = v[indices] in the plant's velocity vector.
        task_dim: m, the rows of x (3 on the mobile manipulator, 2 on the planar arm).

    .. pydrake_system::

        name: TaskSpaceError
        input_ports:
        - plant_state
        - x_d
        - xdot_d
        output_ports:
        - position_error
        - velocity_error
        - end_effector_position

    ``plant_state`` is [ζ; ζ̇]; errors are x − x_d (m) and ẋ − ẋ_d (m/s).
    """

    def __init__(self, kinematics, num_positions, num_velocities, reduced_speed_indices,
                 task_dim=3):
        super().__init__()
        self._kinematics = kinematics
        self._nq = int(num_positions)
        self._speeds = self._nq + np.asarray(reduced_speed_indices, dtype=int)
        self._state_port = self.DeclareVectorInputPort("plant_state",
                                                       self._nq + int(num_velocities))
        m = int(task_dim)
        self._xd_port = self.DeclareVectorInputPort("x_d", m)
        self._xdd_port = self.DeclareVectorInputPort("xdot_d", m)
        DeclareCachedOutputs(self, "errors", self._calc, {self.all_input_ports_ticket()},
                             [("position_error", m, 0), ("velocity_error", m, 1),
                              ("end_effector_position", m, 2)])

    def _calc(self, context, abstract_value):
        state = self._state_port.Eval(context)
        x, J = self._kinematics(state[:self._nq])
        xdot = J @ state[self._speeds]
        abstract_value.set_value((x - self._xd_port.Eval(context),
                                  xdot - self._xdd_port.Eval(context), x))
