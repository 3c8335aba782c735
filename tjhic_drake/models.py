"""The project's model files, and lookups in a plant by scoped name ("model::name").

Everything loads offline from ``models/`` through ``models/package.xml``, so URLs
``package://tjhic_drake/...`` resolve with no network; so do
``package://example-robot-data/...`` once that package (the ``arms`` extra) is installed. Shared by the station (the
simulated hardware) and the controller's own model of the arm.
"""

import importlib.metadata
from pathlib import Path

from pydrake.multibody.parsing import ModelDirectives, Parser, ProcessModelDirectives
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    BodyIndex,
    Frame,
    FrameIndex,
    Joint,
    ModelInstanceIndex,
    RigidBody,
)

from tjhic_drake.errors import ConfigurationError, config_error

def data_dir(name: str) -> Path:
    """The project's folder ``name`` (``models``, ``diagrams``): inside the installed
    package (tjhic_drake/_data/, where a wheel puts it: setup.py), else the source
    tree's (an editable install, a checkout)."""
    package = Path(__file__).resolve().parent
    installed = package / "_data" / name
    return installed if installed.is_dir() else package.parent / name


#: The folder holding package.xml and every model the project ships.
MODELS_DIR = data_dir("models")


def example_robot_data_dir() -> "Path | None":
    """The root of example-robot-data's files (``package://example-robot-data``; the
    ``arms`` extra), or None when it is not installed."""
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    root = Path(distribution.locate_file("cmeel.prefix/share/example-robot-data"))
    return root if root.is_dir() else None


def make_parser(plant: MultibodyPlant) -> Parser:
    """A Parser whose package map knows ``package://tjhic_drake`` and, when installed,
    ``package://example-robot-data``."""
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(MODELS_DIR / "package.xml"))
    root = example_robot_data_dir()
    if root is not None:
        parser.package_map().Add("example-robot-data", str(root))
    return parser


def process_directives(directives: list, plant: MultibodyPlant, parser: Parser) -> None:
    """Drake's ProcessModelDirectives, with its errors (a missing file, a bad URL, a
    model that does not parse) told as an error of the scenario field ``directives``."""
    try:
        ProcessModelDirectives(ModelDirectives(directives=directives), plant, parser)
    except RuntimeError as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise config_error("directives", "(model directives)",
                           f"Drake could not build the scene: {first[:300]}") from None


def find_model_instance(plant: MultibodyPlant, name: str, field: str) -> ModelInstanceIndex:
    """The model instance ``name`` of ``plant``."""
    if plant.HasModelInstanceNamed(name):
        return plant.GetModelInstanceByName(name)
    names = sorted(plant.GetModelInstanceName(ModelInstanceIndex(i))
                   for i in range(plant.num_model_instances()))
    raise ConfigurationError(field, f"{field} = '{name}': no such model in the scene; "
                             f"models there are: {', '.join(names)}")


def find_frame(plant: MultibodyPlant, scoped: str, field: str) -> Frame:
    """The frame ``scoped`` ("model::frame", or "frame" if unique) of ``plant``."""
    return _find(plant, scoped, field, "frame", plant.GetFrameByName,
                 [plant.get_frame(FrameIndex(i)) for i in range(plant.num_frames())])


def find_body(plant: MultibodyPlant, scoped: str, field: str) -> RigidBody:
    """The body ``scoped`` ("model::body", or "body" if unique) of ``plant``."""
    return _find(plant, scoped, field, "body", plant.GetBodyByName,
                 [plant.get_body(BodyIndex(i)) for i in range(plant.num_bodies())])


def _find(plant, scoped: str, field: str, kind: str, get_by_name, candidates):
    """get_by_name(name[, model]) for a scoped name; a ConfigurationError that lists the
    candidates' names when there is no such element."""
    model, _, name = scoped.rpartition("::")
    try:
        if model:
            return get_by_name(name, plant.GetModelInstanceByName(model))
        return get_by_name(name)
    except RuntimeError:
        names = sorted(c.scoped_name().get_full() for c in candidates)
        plural = "bodies" if kind == "body" else f"{kind}s"
        raise ConfigurationError(field, f"{field} = '{scoped}': no such {kind} in the "
                                 f"plant; {plural} there are: {', '.join(names)}") from None


def find_weld_joint(plant: MultibodyPlant, child_frame: Frame,
                    field: str = "station.sensor_child_frame") -> Joint:
    """The weld joint whose child body is ``child_frame``'s body (the wrist sensor's:
    it reads that weld's reaction); a ConfigurationError on ``field`` if there is none."""
    body = child_frame.body()
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.child_body().index() == body.index() and joint.num_velocities() == 0:
            return joint
    raise config_error(
        field, child_frame.scoped_name().get_full(),
        "is not welded to anything: the sensor reading is the reaction force of the weld "
        "that attaches the tool to the arm; add an add_weld directive whose child is it")
