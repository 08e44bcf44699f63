"""The secondary objectives' callables (systems.objectives.objective_specs
.ObjectiveModel) of a fixed-base arm from a URDF: manipulability of the
end effector's position, the joint limits of the URDF, the distance of the
critical points (the controlled joints' child-link origins and the end
effector) to point obstacles."""

import numpy as np

from systems.models.urdf_arm_model import arm_limits
from systems.objectives.objective_specs import ObjectiveModel


def arm_objective_model(model, obstacles=()):
    """ObjectiveModel of a systems.models.urdf_arm_model.UrdfArmModel, every
    joint in the joint-limit objective with the plant's position limits
    (a scenario refuses the joint-limit objective on joints without finite
    ones: diagrams.configs.arm_task_space), obstacles (o, 3) in m."""
    n = model.num_reduced
    limits = arm_limits(model.plant)
    return ObjectiveModel(
        num_reduced=n, kinematics=model.kinematics,
        jacobian_derivatives=model.jacobian_derivatives,
        joint_position_indices=list(range(n)), joint_reduced_indices=list(range(n)),
        joint_lower=limits.lower.tolist(), joint_upper=limits.upper.tolist(),
        critical_points=model.critical_points,
        obstacles=[np.asarray(o, dtype=float) for o in obstacles])
