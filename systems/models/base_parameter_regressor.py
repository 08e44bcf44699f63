"""The Slotine–Li regressor of a MultibodyPlant's tree in its base parameters,
in the form systems.controllers.multipriority_controller.MultiPriorityController takes:

    Y_b(q, q̇, q̇_r, q̈_r) θ_b = M(q) q̈_r + C(q, q̇) q̇_r − τ_g(q) + D q̇_r,

Y_b the identifiable columns of systems.models.rigid_body_tree's `tree_regressor`
and θ_b = K θ their combinations (`base_parameters`, a pivoted QR at random
states, once at construction). For a planar chain in the horizontal plane
(joint axes along gravity) θ_b has 4n − 2 entries: the rotational inertia
about z of each link (about its joint, the links after it folded in), m c_x
and m c_y of links 2 … n (link 1's act through gravity only), and the n
joint frictions. Any n, and the centres of mass anywhere: this is the
regressor for a chain that the paper's closed form (systems.plants.planar_arm.
PlanarRegressor) does not describe. For a 3-D arm from a URDF
(`MakeArmRegressor`): the Panda's 43 inertial combinations (and 7 frictions),
the UR5's 36 (and 6).
"""

import numpy as np

from systems.models.rigid_body_tree import NUM_LINK_PARAMETERS, TreeModel
from systems.models.tree_regressor import (base_parameters, inertial_parameters,
                                           tree_regressor_into)

# The 10 inertial parameters of a link, in `tree_regressor.inertial_parameters`' order.
LINK_PARAMETER_NAMES = ("m", "m c_x", "m c_y", "m c_z", "I_xx", "I_xy", "I_xz", "I_yy", "I_yz",
                        "I_zz")


class BaseParameterRegressor:
    """Y_b of a finalized MultibodyPlant (a tree TreeModel supports).

    Calling it with q, q̇, q̇_r, q̈_r of shape (n,) returns Y_b (n, r);
    `parameters()` is the plant's θ_b (r,). M(q) w = Y_b(q, 0, 0, w) θ_b
    with gravity off (`mass_times`), so the metric of the controller's
    monitor V is θ_b itself.

    Args:
        plant: the model (the controller's own plant, nominal data).
        seed: of the random states the base parameters are found at.
    """

    def __init__(self, plant, seed=0):
        self.model = TreeModel(plant)
        self.base = base_parameters(self.model, np.random.default_rng(seed))
        n = self.model.num_velocities
        self.num_parameters = len(self.base.independent)
        self._Y = np.empty((n, self.model.num_parameters))
        self._zero = np.zeros(n)
        self._no_gravity = np.zeros(3)
        # The body each velocity's link carries (a joint's child), for the names.
        self._link_names = [""] * n
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            for k in range(joint.velocity_start(), joint.velocity_start() + joint.num_velocities()):
                self._link_names[k] = joint.child_body().name()

    def parameters(self):
        """θ_b = K θ (r,) of the plant's inertial parameters and joint damping."""
        return self.base.K @ inertial_parameters(self.model)

    def parameter_names(self):
        """A name per entry of θ_b: its independent column of θ ("I_zz link2",
        "c3" for joint 3's damping); the dependent columns are folded into it
        (θ_b = K θ)."""
        n, names = self.model.num_velocities, []
        for j in self.base.independent:
            if j >= NUM_LINK_PARAMETERS * n:
                names.append(f"c{j - NUM_LINK_PARAMETERS * n + 1}")
            else:
                names.append(f"{LINK_PARAMETER_NAMES[j % NUM_LINK_PARAMETERS]} "
                             f"{self._link_names[j // NUM_LINK_PARAMETERS]}")
        return names

    def __call__(self, q, qd, qd_r, qdd_r):
        model = self.model
        tree_regressor_into(q, qd, qd_r, qdd_r, model.links, model.gravity,
                            model.carries_body, self._Y)
        return self._Y[:, self.base.independent]

    def mass_matrix_metric(self, a):
        """The metric `mass_times` takes for parameters θ_b: θ_b itself."""
        return np.asarray(a, dtype=float)

    def mass_times(self, q, w, metric):
        """M(q) w = Y_b(q, 0, 0, w) θ_b with gravity off, metric = θ_b."""
        model = self.model
        tree_regressor_into(q, self._zero, self._zero, np.asarray(w, dtype=float), model.links,
                            self._no_gravity, model.carries_body, self._Y)
        return self._Y[:, self.base.independent] @ metric


def MakeArmRegressor(plant, seed=0):
    """(regressor, a, names) of a fixed-base arm's finalized plant (a URDF
    arm of systems.plants.urdf_arm, a planar chain): its BaseParameterRegressor
    Y_b, the plant's base parameters a = θ_b (r,) and their names, for
    systems.controllers.multipriority_controller.MultiPriorityController
    (Y_b a = M q̈_r + C(q, q̇) q̇_r + D q̇_r − τ_g). The Panda has r = 50
    (43 inertial combinations and 7 joint frictions), the UR5 42 (36 + 6)."""
    regressor = BaseParameterRegressor(plant, seed)
    return regressor, regressor.parameters(), regressor.parameter_names()
