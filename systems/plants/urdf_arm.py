"""Arms from a robot description no one here wrote: a URDF by path, or by name
from the optional package example-robot-data (`pip install
"drake-redundancy[robots]"`).

    arm = UrdfArmDescription("panda")              # the Franka Panda, fingers locked
    plant = MakeUrdfArmPlant(arm)                  # fixed base, 7 positions
    instance = AddUrdfArm(plant, arm, parent_frame, X_PB)   # mounted on another body

What is built from the file (choices ours, as a robotics user of Drake would
expect):

- the controlled joints (`joints`, default every movable joint) stay; every
  other movable joint is welded at its `locked` position (default 0), so the
  plant's positions are the controlled joints, in the file's order;
- the root link is welded to the world (or to `parent_frame` at X_PB); a
  URDF whose root is welded to a `world` link keeps that weld's pose (after
  X_PB); a floating or planar joint is refused (a fixed base is needed);
- one actuator per controlled joint, its effort limit the joint's
  <limit effort> (∞ if absent); the file's <transmission>s are left out;
- collision geometry is left out (Drake's proximity engine needs .obj meshes,
  and no method here uses contact); visuals load when the mesh package is
  registered, so Meshcat shows the robot.

Every problem with the description raises RobotDataError naming the field
(robot.urdf, robot.joints, robot.locked, robot.end_effector) before a plant exists.
"""

import dataclasses as dc
import importlib.metadata
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from systems.plants.mobile_manipulator import RobotDataError
from systems.plants.model_error import urdf_with_model_error

ROBOT_PACKAGE = "example-robot-data"
INSTALL_HINT = "python3 -m pip install 'drake-redundancy[robots]'"


@dc.dataclass(frozen=True)
class KnownRobot:
    """A robot of example-robot-data: its URDF in the package's share folder,
    its default end-effector frame and the joints left out by default (locked at 0)."""

    urdf: str
    end_effector: str
    locked: tuple = ()
    # A configuration of the controlled joints away from singularities and
    # limits (rad): the usual "ready" pose.
    ready: tuple = ()


_UR_READY = (0.0, -1.571, 1.571, -1.571, -1.571, 0.0)
KNOWN_ROBOTS = {
    "panda": KnownRobot("robots/panda_description/urdf/panda.urdf", "panda_hand_tcp",
                        ("panda_finger_joint1", "panda_finger_joint2"),
                        (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)),
    "ur3": KnownRobot("robots/ur_description/urdf/ur3_robot.urdf", "tool0", (), _UR_READY),
    "ur5": KnownRobot("robots/ur_description/urdf/ur5_robot.urdf", "tool0", (), _UR_READY),
    "ur10": KnownRobot("robots/ur_description/urdf/ur10_robot.urdf", "tool0", (), _UR_READY),
}
_MOVABLE = ("revolute", "continuous", "prismatic")
_FLOATING = ("floating", "planar")


@dc.dataclass(frozen=True)
class UrdfArmDescription:
    """An arm from a URDF (module doc). `urdf`: a name of KNOWN_ROBOTS or a
    path to a .urdf file; `end_effector`: a link or <frame> of the file
    ("" = the known robot's default); `joints`: the controlled joints (() =
    every movable joint but the known robot's locked ones); `locked`: joint
    name → position (rad or m) of joints welded in place."""

    urdf: str
    end_effector: str = ""
    joints: tuple = ()
    locked: dict = dc.field(default_factory=dict)


def robot_package_root():
    """The share folder of example-robot-data (its `robots/` live there), or
    RobotDataError naming robot.urdf with the install line if it is not installed."""
    try:
        distribution = importlib.metadata.distribution(ROBOT_PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        raise RobotDataError("robot.urdf", f"names a robot of the optional package "
                             f"{ROBOT_PACKAGE}, which is not installed ({INSTALL_HINT})") from None
    root = Path(distribution.locate_file("cmeel.prefix/share/example-robot-data"))
    if not (root / "robots").is_dir():
        raise RobotDataError("robot.urdf", f"{ROBOT_PACKAGE} is installed but has no robots "
                             f"folder at {root}")
    return root


def robot_package_installed():
    """True if example-robot-data is installed."""
    try:
        importlib.metadata.distribution(ROBOT_PACKAGE)
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def resolve_urdf(urdf):
    """(path of the URDF, the KnownRobot or None) for a name or a path."""
    if urdf in KNOWN_ROBOTS:
        return robot_package_root() / KNOWN_ROBOTS[urdf].urdf, KNOWN_ROBOTS[urdf]
    path = Path(urdf).expanduser()
    if path.suffix != ".urdf" or not path.is_file():
        raise RobotDataError("robot.urdf", f"{urdf!r} is neither a .urdf file nor a robot of "
                             f"{ROBOT_PACKAGE} ({', '.join(KNOWN_ROBOTS)})")
    return path, None


def _vector(text):
    """The 3 numbers of a URDF attribute (0 if absent); RobotDataError naming robot.urdf."""
    if not text:
        return [0.0, 0.0, 0.0]
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise RobotDataError("robot.urdf", f"{text!r} is not 3 finite numbers")
    return values


def _number(text):
    """A finite number of a URDF attribute, else nan."""
    try:
        value = float(text)
    except ValueError:
        return math.nan
    return value if math.isfinite(value) else math.nan


def _origin(joint):
    """X_PJ of a URDF joint's <origin> (RigidTransform)."""
    origin = joint.find("origin")
    xyz = _vector(origin.get("xyz")) if origin is not None else [0.0] * 3
    rpy = _vector(origin.get("rpy")) if origin is not None else [0.0] * 3
    return RigidTransform(RollPitchYaw(rpy), xyz)


def _set_origin(joint, X):
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    origin.set("xyz", " ".join(repr(float(v)) for v in X.translation()))
    origin.set("rpy", " ".join(repr(float(v)) for v in RollPitchYaw(X.rotation()).vector()))


def _lock(joint, position):
    """Turns a movable URDF joint into a fixed one at `position` along its axis."""
    axis_element = joint.find("axis")
    axis = np.array(_vector(axis_element.get("xyz")) if axis_element is not None else [1, 0, 0])
    if not np.linalg.norm(axis) > 0.0:
        raise RobotDataError("robot.urdf", f"joint {joint.get('name')!r} (locked) has a zero axis")
    axis = axis / np.linalg.norm(axis)
    if joint.get("type") == "prismatic":
        motion = RigidTransform(axis * position)
    else:
        motion = RigidTransform(RotationMatrix(AngleAxis(position, axis)), np.zeros(3))
    _set_origin(joint, _origin(joint) @ motion)
    joint.set("type", "fixed")
    for tag in ("axis", "limit", "dynamics", "mimic", "safety_controller", "calibration"):
        for child in joint.findall(tag):
            joint.remove(child)


def arm_urdf(description):
    """(URDF text, path, controlled joint names, effort limits (N m or N), the
    end-effector frame name, X_W,root of a weld to a `world` link) of
    `description`, checked (module doc); the text is the file with the locked
    joints welded, no collisions, no transmissions, no world link."""
    path, known = resolve_urdf(description.urdf)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise RobotDataError("robot.urdf", f"{path} does not parse as XML: {e}") from None
    if root.tag != "robot":
        raise RobotDataError("robot.urdf", f"{path} is not a URDF (its root element is "
                             f"<{root.tag}>, not <robot>)")
    joints = {j.get("name"): j for j in root.findall("joint")}
    for name, joint in joints.items():
        if joint.get("type") in _FLOATING:
            raise RobotDataError("robot.urdf", f"joint {name!r} is {joint.get('type')}: a fixed "
                                 f"base is needed (weld the root link, or leave the joint out)")
    movable = [name for name, j in joints.items() if j.get("type") in _MOVABLE]
    default_locked = known.locked if known is not None else ()
    controlled = list(description.joints) or [j for j in movable if j not in default_locked]
    for k, name in enumerate(controlled):
        if name not in joints:
            raise RobotDataError(f"robot.joints[{k}]", f"{name!r} is not a joint of {path.name} "
                                 f"(movable joints: {', '.join(movable)})")
        if name not in movable:
            raise RobotDataError(f"robot.joints[{k}]", f"{name!r} is a {joints[name].get('type')} "
                                 f"joint, not a movable one ({', '.join(movable)})")
        if controlled.index(name) < k:
            raise RobotDataError(f"robot.joints[{k}]", f"repeats {name!r}")
    for name, position in description.locked.items():
        if name not in movable:
            raise RobotDataError("robot.locked", f"{name!r} is not a movable joint of "
                                 f"{path.name} ({', '.join(movable)})")
        if name in controlled:
            raise RobotDataError("robot.locked", f"{name!r} is also in robot.joints")
        if not math.isfinite(position):
            raise RobotDataError(f"robot.locked.{name}", f"must be finite, got {position}")
    end_effector = description.end_effector or (known.end_effector if known else "")
    frames = [e.get("name") for e in root.findall("link")] + \
        [e.get("name") for e in root.findall("frame")]
    if end_effector not in frames:
        raise RobotDataError("robot.end_effector", f"{end_effector!r} is not a link or frame of "
                             f"{path.name} (links: {', '.join(e.get('name') for e in root.findall('link'))})")
    for link in root.findall("link"):  # Drake replaces a negative mass, with a warning
        mass = link.find("inertial/mass")
        if mass is not None and not _number(mass.get("value", "0")) >= 0.0:
            raise RobotDataError("robot.urdf", f"link {link.get('name')!r} has mass "
                                 f"{mass.get('value')}: a mass is finite and ≥ 0")
    effort = []
    for name in controlled:
        limit = joints[name].find("limit")
        text = limit.get("effort", "inf") if limit is not None else "inf"
        value = math.inf if text.strip() == "inf" else _number(text)
        if math.isnan(value):
            raise RobotDataError("robot.urdf", f"joint {name!r}: effort limit {text!r} is not "
                                 f"a number")
        effort.append(value if value > 0 else math.inf)
    for name in movable:
        if name not in controlled:
            _lock(joints[name], description.locked.get(name, 0.0))
    for link in root.findall("link"):
        for collision in link.findall("collision"):
            link.remove(collision)
    for mesh in root.iter("mesh"):  # the text is parsed without the file's folder
        filename = mesh.get("filename", "")
        if filename and "://" not in filename and not Path(filename).is_absolute():
            mesh.set("filename", (path.parent.resolve() / filename).resolve().as_uri())
    for transmission in root.findall("transmission"):
        root.remove(transmission)
    for joint in joints.values():  # tags Drake's parser ignores (with a warning each)
        for tag in ("safety_controller", "calibration"):
            for child in joint.findall(tag):
                joint.remove(child)
    X_world_root = _unweld_world(root)
    # The file's order of the controlled joints is the plant's; keep the user's order for
    # the checks above, report the plant's.
    order = [name for name in joints if name in controlled]
    effort = [effort[controlled.index(name)] for name in order]
    return ET.tostring(root, encoding="unicode"), path, order, effort, end_effector, X_world_root


def _unweld_world(root):
    """Removes a `world` link and the fixed joint from it, if the file has
    them, and returns that joint's X_W,root (identity if none): the arm is
    then welded where AddUrdfArm puts it."""
    X = RigidTransform()
    welds = [j for j in root.findall("joint")
             if j.find("parent") is not None and j.find("parent").get("link") == "world"]
    if len(welds) > 1:
        raise RobotDataError("robot.urdf", f"joints {', '.join(j.get('name') for j in welds)} "
                             f"all attach to world; an arm has one root link")
    for joint in welds:
        X = _origin(joint)
        root.remove(joint)
    for link in root.findall("link"):
        if link.get("name") == "world":
            root.remove(link)
    return X


@dc.dataclass(frozen=True)
class UrdfArm:
    """What AddUrdfArm added: the model instance, the controlled joints (the
    plant's order), their effort limits, the end-effector frame's name."""

    instance: object
    joints: tuple
    effort_limits: tuple
    end_effector: str
    path: str


def _add_enclosing_packages(package_map, path):
    """Registers the ROS packages (a package.xml) in the folders enclosing
    the URDF at `path`, so that its package:// meshes resolve."""
    for folder in path.resolve().parents:
        manifest = folder / "package.xml"
        if manifest.is_file():
            try:
                package_map.AddPackageXml(str(manifest))
            except Exception:  # a bad or repeated manifest: its meshes are then unresolved
                pass


def AddUrdfArm(plant, description, parent_frame=None, X_PB=None, model_error=None):
    """Parses the arm of `description` into `plant` (before Finalize), its
    root link welded to parent_frame (default: the world) at X_PB (default:
    identity), one actuator per controlled joint; returns a UrdfArm.
    model_error: an optional systems.plants.model_error.ModelError of this
    plant (its scale factors for the controlled joints' child links, base to
    tip; the payload at the end effector)."""
    text, path, joints, effort, end_effector, X_world_root = arm_urdf(description)
    if model_error is not None and not model_error.validate(len(joints)).is_nominal:
        children = {j.get("name"): j.find("child").get("link")
                    for j in ET.fromstring(text).findall("joint")}
        text = urdf_with_model_error(text, [children[name] for name in joints], end_effector,
                                     model_error)
        effort = [limit * model_error.effort_limit_scale for limit in effort]
    parser = Parser(plant)
    if description.urdf in KNOWN_ROBOTS:
        parser.package_map().Add(ROBOT_PACKAGE, str(robot_package_root()))
    else:
        _add_enclosing_packages(parser.package_map(), path)
    try:
        (instance,) = parser.AddModelsFromString(text, "urdf")
    except Exception as e:  # whatever Drake's parser raises (RuntimeError so far)
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        # (the line is of the rewritten text, not of the file)
        first = re.sub(r"^<literal-string>\.urdf:\d+: error: ", "", first)
        raise RobotDataError("robot.urdf", f"{path} does not parse: {first}") from None
    world = plant.world_body()
    roots = [plant.get_body(index) for index in plant.GetBodyIndices(instance)
             if not any(plant.get_joint(j).child_body().index() == index
                        for j in plant.GetJointIndices(instance))]
    if len(roots) != 1:
        raise RobotDataError("robot.urdf", f"{path.name} has {len(roots)} root links; an arm "
                             f"has one")
    plant.WeldFrames(parent_frame if parent_frame is not None else world.body_frame(),
                     roots[0].body_frame(),
                     (X_PB if X_PB is not None else RigidTransform()) @ X_world_root)
    for name, limit in zip(joints, effort):
        plant.AddJointActuator(f"{name}_actuator", plant.GetJointByName(name, instance), limit)
    return UrdfArm(instance, tuple(joints), tuple(effort), end_effector, str(path))


def MakeUrdfArmPlant(description, model_error=None):
    """A finalized continuous MultibodyPlant of the arm alone on a fixed base
    (with an optional ModelError, as AddUrdfArm), and its UrdfArm;
    RobotDataError if a controlled joint moves no mass."""
    plant = MultibodyPlant(time_step=0.0)
    arm = AddUrdfArm(plant, description, model_error=model_error)
    plant.Finalize()
    check_inertia(plant, arm)
    return plant, arm


def check_inertia(plant, arm):
    """RobotDataError naming robot.urdf if the mass matrix at q = 0 is not
    positive definite: a controlled joint that moves no inertia (a link
    without <inertial>), named with the link it moves."""
    context = plant.CreateDefaultContext()
    M = plant.CalcMassMatrix(context)
    for name in arm.joints:
        joint = plant.GetJointByName(name, arm.instance)
        i = joint.velocity_start()
        if not M[i, i] > 1e-12:
            raise RobotDataError("robot.urdf", f"link {joint.child_body().name()!r} (moved by "
                                 f"joint {name!r}) has no inertia: the mass matrix is singular")
    if np.linalg.eigvalsh(M).min() <= 1e-12 * max(1.0, np.abs(M).max()):
        raise RobotDataError("robot.urdf", "the mass matrix at q = 0 is singular (links "
                             "without inertia)")
