"""Which arm a scenario runs (scenario field ``arm``): one of the shipped arms, or any
URDF, SDF or MJCF file.

With ``arm`` given, the scene's arm, its wrist sensor and the eraser pad come from it,
and ``directives`` hold the rest of the scene (the table). Without it (``arm: null``, the
REDIESTRO scenarios' form), the directives compose the whole scene themselves.

A shipped arm (SHIPPED_ARMS) fills every field the scenario leaves empty: its file, base
link, mount link and locked joints. Files of ``example-robot-data`` (the ``arms`` extra,
``pip install -e ".[arms]"``) are named ``package://example-robot-data/robots/...``.
"""

import dataclasses as dc
import re
import typing
from pathlib import Path

from pydrake.common.schema import Transform

from tjhic_drake.errors import config_error
from tjhic_drake.validation import path_problem, require_range, require_vector

#: Model file extensions Drake parses.
MODEL_EXTENSIONS = (".urdf", ".sdf", ".xml")
#: ArmConfig.mount_tolerance_deg's default (also for scenes of directives, with no arm)
MOUNT_TOLERANCE_DEG = 30.0


def model_path_problem(path: Path) -> "str | None":
    """Why ``path`` is not a model file Drake could read, in the words of one error line
    (a folder names the model files in it), or None."""
    if path.is_dir():
        inside = sorted(p.name for p in path.iterdir()
                        if p.suffix.lower() in MODEL_EXTENSIONS)[:3]
        return "is a folder; give the model file in it" + (
            f" ({', '.join(inside)})" if inside else "")
    problem = path_problem(path)
    return f"{problem}; give the path of a URDF, SDF or MJCF file" if problem else None


@dc.dataclass
class ArmConfig:
    """The arm of a scenario, and how the station mounts it.

    Attributes:
        model: a shipped arm (``rediestro``, ``panda``, ``ur5``) or a model file:
            a path (relative to the working folder), or a ``package://`` URL of the
            project's models (``tjhic_drake``) or of ``example-robot-data``.
        base_link: the arm's link welded to the world (default: the shipped arm's, else
            the model's first link).
        base_pose: X_WB, the pose of the base link in the world.
        mount_link: the link, or frame, the wrist sensor and the eraser pad are welded
            to (default: the shipped arm's flange).
        mount_offset: X_LM, the pose of the sensor's mounting plane (the pad's
            ``pad_mount`` frame, z out of the arm) in the mount link's frame.
        locked_joints: joints welded at their default position (0, or the nearest
            limit), e.g. the Panda's fingers; the controlled joints q are the others.
        effort_limits: N·m (or N), one per controlled joint, used when the model has no
            actuators (a URDF without transmissions): the station adds one per joint
            with this limit; empty: the model file's own ``<limit effort>``.
        mount_tolerance_deg: deg, how far the pad's face normal may point from the
            flange's axis (and, with task.face_surface off, from the surface at the
            start) before the run refuses the mount (tjhic_drake.run.checks); raise it
            for a pad meant to sit at an angle.
        keep_collision: keep the arm's own collision geometry. Off by default: the
            task's only contact is the pad's with the surface, and the published models'
            collision meshes have no hydroelastic properties, so Drake's hydroelastic
            contact could not use them anyway; the recording shows the visual meshes.
            On, it needs ``plant_config.contact_model: hydroelastic_with_fallback``
            (point contact for those meshes; checked at load).
    """

    model: str = ""
    base_link: str = ""
    base_pose: Transform = dc.field(default_factory=Transform)
    mount_link: str = ""
    mount_offset: Transform = dc.field(default_factory=Transform)
    locked_joints: typing.List[str] = dc.field(default_factory=list)
    effort_limits: typing.List[float] = dc.field(default_factory=list)
    keep_collision: bool = False
    mount_tolerance_deg: float = MOUNT_TOLERANCE_DEG

    def validate(self, field: str) -> None:
        """Checks what can be checked without the model file (the file itself, and the
        names in it, are checked when it is read: tjhic_drake.arms.scene)."""
        if not self.model:
            raise config_error(f"{field}.model", self.model, "must name an arm: one of "
                               f"{', '.join(SHIPPED_ARMS)}, or a URDF, SDF or MJCF file")
        folder = Path(self.model).expanduser()
        if self.model not in SHIPPED_ARMS and folder.is_dir():
            raise config_error(f"{field}.model", self.model, model_path_problem(folder))
        if self.model not in SHIPPED_ARMS and not self.model.lower().endswith(
                MODEL_EXTENSIONS):
            raise config_error(f"{field}.model", self.model, "is neither a shipped arm ("
                               f"{', '.join(SHIPPED_ARMS)}) nor a model file (a name ending "
                               f"in {', '.join(MODEL_EXTENSIONS)})")
        if self.model not in SHIPPED_ARMS and not self.model.startswith("package://"):
            problem = model_path_problem(folder if not self.model.startswith("file://")
                                         else Path(self.model[len("file://"):]))
            if problem:
                raise config_error(f"{field}.model", self.model, problem)
        require_range(f"{field}.mount_tolerance_deg", self.mount_tolerance_deg, 0.0,
                         180.0, "deg")
        require_vector(f"{field}.effort_limits", self.effort_limits, positive=True,
                       what="effort limits in N·m, one per controlled joint")
        for i, name in enumerate(self.locked_joints):
            if not name:
                raise config_error(f"{field}.locked_joints[{i}]", name,
                                   "must name a joint of the arm")
        for name in ("base_pose", "mount_offset"):
            transform = getattr(self, name)
            if transform.base_frame:
                raise config_error(f"{field}.{name}.base_frame", transform.base_frame,
                                   "is not used here: leave it out (base_pose is in the "
                                   "world, mount_offset in the mount link)")

    def instance_name(self) -> str:
        """The model instance name the arm gets when the scenario names none: a shipped
        arm's name, else its model file's name (letters, digits and _ only)."""
        if self.model in SHIPPED_ARMS:
            return self.model
        stem = self.model.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        return re.sub(r"[^A-Za-z0-9_]", "_", stem) or "arm"

    def resolved(self) -> "ArmConfig":
        """A copy with the shipped arm's defaults in every field left empty."""
        preset = SHIPPED_ARMS.get(self.model)
        if preset is None:
            return dc.replace(self)
        return dc.replace(
            self, model=preset.file, base_link=self.base_link or preset.base_link,
            mount_link=self.mount_link or preset.mount_link,
            locked_joints=self.locked_joints or list(preset.locked_joints))


@dc.dataclass(frozen=True)
class ShippedArm:
    """A known arm model: where its file is, and how it mounts."""

    file: str
    base_link: str
    mount_link: str
    locked_joints: tuple = ()


_ERD = "package://example-robot-data/robots"

#: The arms a scenario may name by ``arm.model``.
SHIPPED_ARMS = {
    "rediestro": ShippedArm("package://tjhic_drake/rediestro/rediestro.sdf", "link0",
                            "flange"),
    # Franka Emika Panda with its hand; the pad mounts at the hand's tool centre point.
    "panda": ShippedArm(f"{_ERD}/panda_description/urdf/panda.urdf", "panda_link0",
                        "panda_hand_tcp", ("panda_finger_joint1", "panda_finger_joint2")),
    # Universal Robots UR5; tool0 is the ISO flange (z out of the arm).
    "ur5": ShippedArm(f"{_ERD}/ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"),
}
