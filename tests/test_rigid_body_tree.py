"""TreeModel: M(q) and h = C(q, v) v − τ_g(q) against Drake's MultibodyPlant
for the mobile manipulator (planar base, wheels, arm), the planar arm (from its
URDF) and a chain with prismatic joints and rotated joint frames; unsupported
trees are refused by name."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (FixedOffsetFrame, PrismaticJoint, RevoluteJoint,
                                    SpatialInertia, UnitInertia)

from systems import planar_arm
from systems.mobile_manipulator import AddMobileManipulator
from systems.rigid_body_tree import TreeModel

rng = np.random.default_rng(4)


def drake_terms(plant, q, v):
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    return (plant.CalcMassMatrix(context),
            plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context))


def mobile_plant():
    plant = MultibodyPlant(0.0)
    AddMobileManipulator(plant)
    plant.Finalize()
    return plant


def mixed_chain():
    """World → prismatic (tilted frame) → revolute → prismatic → revolute, with
    off-axis centres of mass, full inertias and joint damping."""
    plant = MultibodyPlant(0.0)
    parent = plant.world_body()
    for i, (Joint, axis) in enumerate([(PrismaticJoint, [0.0, 0.6, 0.8]),
                                       (RevoluteJoint, [1.0, 0.0, 0.0]),
                                       (PrismaticJoint, [0.0, 0.0, 1.0]),
                                       (RevoluteJoint, [0.0, 0.8, -0.6])]):
        inertia = SpatialInertia.MakeFromCentralInertia(
            1.0 + i, [0.1 * i, -0.05, 0.2],
            UnitInertia(0.3, 0.35, 0.4 + 0.05 * i, 0.01, -0.02, 0.03) * (1.0 + i))
        body = plant.AddRigidBody(f"body{i}", inertia)
        X_PF = RigidTransform(RollPitchYaw(0.3 * i, -0.2, 0.1 * i), [0.2, -0.1 * i, 0.3])
        frame = plant.AddFrame(FixedOffsetFrame(f"F{i}", parent.body_frame(), X_PF))
        joint = plant.AddJoint(Joint(f"joint{i}", frame, body.body_frame(), axis))
        joint.set_default_damping(0.2 + 0.1 * i)
        parent = body
    plant.Finalize()
    return plant


def planar_arm_plant():
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(planar_arm.URDF_PATH))
    plant.Finalize()
    return plant


@pytest.mark.parametrize("make", [mobile_plant, mixed_chain, planar_arm_plant])
def test_mass_matrix_and_bias_match_the_plant(make):
    plant = make()
    model = TreeModel(plant)
    n = plant.num_velocities()
    for _ in range(5):
        q, v = rng.normal(size=n) * 2.0, rng.normal(size=n) * 3.0
        M, h = model(q, v)
        M_drake, h_drake = drake_terms(plant, q, v)
        scale = np.abs(M_drake).max()
        np.testing.assert_allclose(M, M_drake, atol=1e-13 * scale)
        np.testing.assert_allclose(h, h_drake, atol=1e-12 * max(np.abs(h_drake).max(), 1.0))


def test_unsupported_trees_are_refused_by_name():
    plant = MultibodyPlant(0.0)
    plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(1.0, 0.1))
    plant.Finalize()  # a free body: a quaternion floating joint
    with pytest.raises(ValueError, match="TreeModel: joint .*quaternion_floating.* is not supported"):
        TreeModel(plant)
