"""An arm's model file, made usable by Drake: located, and rewritten into a cache.

Published arm models need six changes before Drake's hydroelastic station can use them:

* **STL meshes.** Drake's parser builds convex hulls only of .obj, .vtk and .gltf meshes
  ("MakeConvexHull only applies to .obj, .vtk, and .gltf meshes"), and Meshcat shows no
  STL. Each STL mesh is converted to OBJ with trimesh.
* **Collision geometry.** The arm's own collision elements are dropped (unless
  ``arm.keep_collision``): the task's only contact is the pad's with the surface, and the
  published collision meshes carry no hydroelastic properties.
* **Mimic joints.** A ``<mimic>`` coupling that involves a locked joint (the Panda's
  second finger mimics the first) is dropped: a locked joint is welded, and Drake removes
  no joint that a constraint couples.
* **Tags Drake ignores.** ``<safety_controller>`` (the Panda's; Drake warns of each
  and ignores it) is dropped.
* **A world link.** A URDF whose root is a link named ``world`` (the UR and xArm files)
  is already welded to the world; that link and its joints are dropped, so that the
  station welds the base at ``arm.base_pose``.
* **A material defined twice.** A URDF that defines one material name twice with
  different colours (example-robot-data's Kinova: ``carbon_fiber``) is refused by Drake
  ("Material 'carbon_fiber' was previously defined") and accepted by other tools; the
  first definition is kept, each later one becomes a reference to it, and a warning
  names the material and the colours.

The rewritten file, and the converted meshes, go to a cache outside the repository
(``$TJHIC_DRAKE_CACHE``, else ``$XDG_CACHE_HOME/tjhic_drake``, else
``~/.cache/tjhic_drake``; where that cannot be written, a temporary folder, with one
warning), named by the SHA-256 of what they were made from (the model file and every
mesh it names), so a model is converted once and an edited source file or mesh gets a
new entry. Each entry has its own SHA-256 beside it, checked when it is used: a
truncated or corrupt entry is made again. Files are written whole
(a temporary file, then os.replace). Every mesh reference in the rewritten file is an
absolute ``file://`` URL (an absolute path in MJCF). In an MJCF file each geom is both a
drawing and a collision shape: unless ``keep_collision`` it is made a drawing only.
"""

import hashlib
import logging
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

from pydrake.multibody.parsing import PackageMap

from tjhic_drake.arms.arm_config import model_path_problem
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.atomic_files import can_write_in, write_atomically
from tjhic_drake.validation import path_problem

_LOG = logging.getLogger("tjhic_drake")

#: The version of the rewrite below; part of every cache key.
REWRITE_VERSION = "4"
#: Namespaces kept with their prefixes when an SDF file is rewritten.
ET.register_namespace("drake", "http://drake.mit.edu")


def cache_dir() -> Path:
    """The folder of converted models (module docstring), checked to be writable.
    ``$TJHIC_DRAKE_CACHE`` that cannot be written is a ConfigurationError naming it; the
    default place (``$XDG_CACHE_HOME``, else ``~/.cache``; an empty or unset ``HOME``
    has none) that cannot be, a temporary folder with one warning."""
    if os.environ.get("TJHIC_DRAKE_CACHE"):
        # absolute: the converted models are named by file:// URLs ("relcache/..."
        # resolved against the model's own folder, not the working one); "~" as a shell
        # would expand it
        folder = Path(os.environ["TJHIC_DRAKE_CACHE"]).expanduser().absolute()
        if not can_write_in(folder, make=True):
            raise ConfigurationError("TJHIC_DRAKE_CACHE", (
                f"TJHIC_DRAKE_CACHE = '{folder}': the model cache cannot be written there; "
                "point it at a folder you can write to, or unset it"))
        return folder
    home = os.environ.get("HOME", "")
    base = os.environ.get("XDG_CACHE_HOME") or (Path(home) / ".cache" if home.strip()
                                                else None)
    if base is not None and can_write_in(Path(base) / "tjhic_drake", make=True):
        return Path(base) / "tjhic_drake"
    fallback = Path(tempfile.gettempdir()) / f"tjhic_drake_cache_{os.getuid()}"
    if fallback not in _WARNED:
        _WARNED.add(fallback)
        _LOG.warning("the model cache %s cannot be written; using %s for this process "
                     "(set TJHIC_DRAKE_CACHE to keep converted models)",
                     base and Path(base) / "tjhic_drake" or "(no HOME)", fallback)
    if not can_write_in(fallback, make=True):
        raise ConfigurationError("TJHIC_DRAKE_CACHE", (
            f"no writable model cache (tried {base} and {fallback}): set "
            "TJHIC_DRAKE_CACHE to a folder you can write to"))
    return fallback


_WARNED: set = set()


def _cached(target: Path) -> bool:
    """Whether a cache entry is there and whole: its content matches the SHA-256 written
    beside it when it was made (a truncated or edited entry is made again)."""
    digest = target.with_name(target.name + ".sha256")
    try:
        return (target.is_file() and digest.is_file() and digest.read_text().strip()
                == hashlib.sha256(target.read_bytes()).hexdigest())
    except OSError:
        return False


def _cached_meshes(model: Path) -> list:
    """The converted meshes (cache entries) a cached model file points at: a model entry
    is whole only when they are too (a corrupted OBJ was used silently, the model's own
    entry being intact)."""
    meshes = cache_dir() / "meshes"
    return [Path(found) for found in re.findall(
        re.escape(str(meshes)) + r"/[0-9a-f]+\.obj", model.read_text(errors="replace"))]


def _write_cached(target: Path, text: str) -> None:
    """A cache entry and its SHA-256 beside it, each written whole. A file of the cache
    where the entry's folder belongs (a damaged cache: FileExistsError, exit 2, before)
    is removed, and the entry made."""
    data = text.encode("utf-8")
    root = cache_dir()
    for folder in reversed(target.parents):
        if folder.is_relative_to(root) and folder != root and \
                (folder.is_file() or folder.is_symlink()) and not folder.is_dir():
            _LOG.warning("the model cache held a file where the folder %s belongs; "
                         "replaced", folder)
            folder.unlink()
    if target.is_dir() and not target.is_symlink():
        import shutil

        shutil.rmtree(target)                    # a folder where the entry's file goes
    target.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(target, lambda f: f.write_bytes(data))
    write_atomically(target.with_name(target.name + ".sha256"),
                     lambda f: f.write_text(hashlib.sha256(data).hexdigest()))


def locate(model: str, package_map: PackageMap, field: str) -> Path:
    """The file ``model`` names (a ``package://`` URL or a path); ConfigurationError
    ``field`` if it does not exist, saying how to get it."""
    if model.startswith("package://"):
        package = model[len("package://"):].split("/", 1)[0]
        if not package_map.Contains(package):
            fix = ('install the "arms" extra: pip install -e ".[arms]"'
                   if package == "example-robot-data" else
                   "the known packages are " + ", ".join(sorted(package_map.GetPackageNames())))
            raise ConfigurationError(field, f"{field} = '{model}': the package '{package}' "
                                     f"is not installed; {fix}")
        path = Path(package_map.ResolveUrl(model))
    elif model.startswith("file://"):
        path = Path(model[len("file://"):])
    else:
        path = Path(model).expanduser()
    problem = model_path_problem(path)
    if problem:
        raise ConfigurationError(field, f"{field} = '{model}' ({path}): {problem}")
    return path.resolve()


def prepared_model(source: Path, package_map: PackageMap, keep_collision: bool,
                   locked_joints: list, field: str) -> Path:
    """The file Drake should parse for ``source`` (module docstring): its rewritten copy
    in the cache."""
    text = source.read_bytes()
    try:
        root = parse_xml(text)
    except ET.ParseError as e:
        raise ConfigurationError(field, f"{field} = '{source}': is not valid XML ({e}); "
                                 "give a URDF, SDF or MJCF file") from None
    # The key covers every file the rewrite reads: the model and each mesh it names (an
    # edited STL gets a new entry, and a new OBJ), with the rewrite's own settings.
    folder = _mesh_folder(root, source)
    meshes = [_mesh_bytes(reference, folder, package_map)
              for reference in _mesh_references(root)]
    key = hashlib.sha256(b"\0".join([REWRITE_VERSION.encode(), str(source).encode(),
                                     b"k" if keep_collision else b"d",
                                     " ".join(sorted(locked_joints)).encode(),
                                     text, *meshes])).hexdigest()
    target = cache_dir() / "models" / key[:16] / source.name
    if _cached(target) and all(_cached(mesh) for mesh in _cached_meshes(target)):
        return target
    if root.tag not in ("robot", "sdf", "mujoco"):
        raise ConfigurationError(field, f"{field} = '{source}': its root element is "
                                 f"<{root.tag}>, neither a URDF <robot>, an <sdf> nor an "
                                 "MJCF <mujoco>")
    if root.tag == "mujoco":
        _rewrite_mjcf(root, source, package_map, keep_collision, field)
        return _write_model(root, target)
    if not keep_collision:
        _drop_all(root, "collision")
    if root.tag == "robot":
        _drop_world_link(root)
        _drop_mimics_of(root, set(locked_joints))
        _drop_all(root, "safety_controller")
        _keep_first_material_definitions(root, source)
    for element in root.iter():
        # URDF: <mesh filename=...>; SDF: <mesh><uri>...</uri></mesh>, whose <mesh>
        # has no filename (its <uri> is the reference)
        urdf_mesh = element.tag == "mesh" and element.get("filename") is not None
        if urdf_mesh or element.tag == "uri" or element.tag.endswith("}uri"):
            _point_at_usable_mesh(element, source, package_map, field)
    return _write_model(root, target)


def _mesh_references(root: ET.Element) -> list:
    """The mesh references of a model file, as written: URDF ``<mesh filename>``, SDF
    ``<uri>`` (model:// includes aside), MJCF ``<mesh file>``."""
    found = []
    for element in root.iter():
        if element.tag == "mesh":
            found.append(element.get("filename") or element.get("file") or "")
        elif element.tag == "uri" or element.tag.endswith("}uri"):
            found.append(element.text or "")
    return [r.strip() for r in found if r.strip() and not r.strip().startswith("model://")]


def _mesh_folder(root: ET.Element, source: Path) -> Path:
    """The folder a model's relative mesh references start from: the file's, or for MJCF
    its ``<compiler meshdir>`` (else ``assetdir``) under it."""
    compiler = root.find("compiler") if root.tag == "mujoco" else None
    if compiler is None:
        return source.parent
    return source.parent / (compiler.get("meshdir") or compiler.get("assetdir") or ".")


def _mesh_bytes(reference: str, folder: Path, package_map: PackageMap) -> bytes:
    """What a mesh reference's file holds, for the cache key (b"" when it cannot be found
    here: the rewrite then says which, in one line)."""
    try:
        return _mesh_path(reference, folder, package_map, folder, "").read_bytes()
    except (ConfigurationError, OSError):
        return b""


def _write_model(root: ET.Element, target: Path) -> Path:
    _write_cached(target, ET.tostring(root, encoding="unicode"))
    return target


def _rewrite_mjcf(root: ET.Element, source: Path, package_map: PackageMap,
                  keep_collision: bool, field: str) -> None:
    """An MJCF file's part of the module docstring: its geoms (each both a drawing and a
    collision shape in MJCF) made drawings only (``contype`` and ``conaffinity`` 0,
    unless ``keep_collision``), and its meshes absolute, STL converted to OBJ (relative
    to ``<compiler meshdir>``, else ``assetdir``, else the file's folder)."""
    if not keep_collision:
        for geom in root.iter("geom"):
            geom.set("contype", "0")
            geom.set("conaffinity", "0")
    folder = _mesh_folder(root, source)
    compiler = root.find("compiler")
    if compiler is not None:                       # the meshes are made absolute below
        for name in ("meshdir", "assetdir"):
            compiler.attrib.pop(name, None)
    for mesh in root.iter("mesh"):
        reference = (mesh.get("file") or "").strip()
        if not reference:
            continue
        mesh.set("file", str(_usable_mesh(reference, folder, package_map, source, field)))


def parse_xml(text: bytes) -> ET.Element:
    """The root of a model file. Drake's SDF files may use the ``drake:`` prefix without
    declaring it (Drake's parser allows that; ElementTree does not), so it is declared
    here when missing."""
    if b"drake:" in text and b"xmlns:drake" not in text:
        text = re.sub(rb"<(sdf|robot)(\s|>)", rb'<\1 xmlns:drake="http://drake.mit.edu"\2',
                      text, count=1)
    return ET.fromstring(text)


def _drop_all(root: ET.Element, tag: str) -> None:
    for parent in root.iter():
        for child in [c for c in parent if c.tag == tag]:
            parent.remove(child)


def _drop_mimics_of(robot: ET.Element, locked: set) -> None:
    """The ``<mimic>`` of every URDF joint that is locked or mimics a locked one."""
    for joint in robot.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None and (joint.get("name") in locked
                                  or mimic.get("joint") in locked):
            joint.remove(mimic)


def _keep_first_material_definitions(robot: ET.Element, source: Path) -> None:
    """Every URDF ``<material name=...>`` defined again with another colour or texture
    after its first definition is made a reference to the first (module docstring)."""
    first = {}
    for material in robot.iter("material"):
        name = material.get("name")
        definition = [ET.tostring(child) for child in material]
        if not name or not definition:
            continue
        if name not in first:
            first[name] = definition
        elif definition != first[name]:
            _LOG.warning("%s: material '%s' is defined again with another colour; Drake "
                         "refuses that, so the first definition is kept", source, name)
            for child in list(material):
                material.remove(child)


def _drop_world_link(robot: ET.Element) -> None:
    """A URDF's ``world`` link and the joints from it (module docstring)."""
    for child in list(robot):
        if child.tag == "link" and child.get("name") == "world":
            robot.remove(child)
        elif child.tag == "joint":
            parent = child.find("parent")
            if parent is not None and parent.get("link") == "world":
                robot.remove(child)


def _mesh_path(reference: str, folder: Path, package_map: PackageMap, source: Path,
               field: str) -> Path:
    """The file a mesh reference names (a ``package://`` or ``file://`` URL, or a path
    relative to ``folder``); a ConfigurationError on ``field`` naming the reference when
    there is none."""
    if reference.startswith("package://"):
        try:
            path = Path(package_map.ResolveUrl(reference))
        except RuntimeError:
            raise ConfigurationError(field, f"{field} = '{source}': its mesh '{reference}' "
                                     "is in a package Drake does not know") from None
    elif reference.startswith("file://"):
        path = Path(reference[len("file://"):])
    else:
        path = folder / reference
    problem = path_problem(path)
    if problem:
        raise ConfigurationError(field, f"{field} = '{source}': its mesh '{reference}' "
                                 f"{'does not exist' if problem == 'no such file' else problem}"
                                 f" ({path})")
    return path.resolve()


def _usable_mesh(reference: str, folder: Path, package_map: PackageMap, source: Path,
                 field: str) -> Path:
    """_mesh_path, an STL converted to OBJ."""
    path = _mesh_path(reference, folder, package_map, source, field)
    return _obj_of_stl(path, field) if path.suffix.lower() == ".stl" else path


def _point_at_usable_mesh(element: ET.Element, source: Path, package_map: PackageMap,
                          field: str) -> None:
    """Rewrites one mesh reference (URDF ``<mesh filename>``, SDF ``<uri>``) as an
    absolute file:// URL, converted to OBJ if it is an STL."""
    reference = element.get("filename") if element.tag == "mesh" else (element.text or "")
    reference = reference.strip()
    if not reference or reference.startswith("model://"):
        return
    url = f"file://{_usable_mesh(reference, source.parent, package_map, source, field)}"
    if element.tag == "mesh":
        element.set("filename", url)
    else:
        element.text = url


def _obj_of_stl(stl: Path, field: str) -> Path:
    """The OBJ conversion of ``stl`` (trimesh), cached by the STL's hash."""
    data = stl.read_bytes()
    target = cache_dir() / "meshes" / f"{hashlib.sha256(data).hexdigest()[:16]}.obj"
    if _cached(target):
        return target
    try:
        import trimesh
    except ImportError:
        raise ConfigurationError(field, f"{field}: the model has STL meshes, which need "
                                 'trimesh to convert: pip install -e ".[arms]"') from None
    quiet = logging.getLogger("trimesh")
    level = quiet.level
    quiet.setLevel(logging.ERROR)       # its optional-dependency tracebacks, per mesh
    try:
        mesh = trimesh.load(str(stl), file_type="stl", force="mesh")
        if not len(mesh.faces):
            raise ValueError("no faces")
        obj = mesh.export(file_type="obj", include_normals=True)
    except Exception as e:  # noqa: BLE001 -- whatever a corrupt file makes trimesh raise
        raise ConfigurationError(field, (
            f"{field}: its mesh '{stl}' cannot be read as an STL file "
            f"({type(e).__name__}: {e}); repair or replace it")) from None
    finally:
        quiet.setLevel(level)
    _write_cached(target, obj)
    return target


def effort_limits_in_file(source: Path) -> dict:
    """{joint name: effort limit} as the model file gives them (URDF ``<limit effort>``,
    SDF ``<axis><limit><effort>``); limits that are missing, zero or negative are left
    out."""
    try:
        root = parse_xml(source.read_bytes())
    except (ET.ParseError, OSError):
        return {}
    limits = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        value = None
        urdf_limit = joint.find("limit")
        if urdf_limit is not None:
            value = urdf_limit.get("effort")
        sdf_effort = joint.find("axis/limit/effort")
        if sdf_effort is not None:
            value = sdf_effort.text
        try:
            effort = float(value)
        except (TypeError, ValueError):
            continue
        if name and effort > 0 and effort != float("inf"):
            limits[name] = effort
    return limits
