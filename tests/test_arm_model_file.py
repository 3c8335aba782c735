"""tjhic_drake/arms/model_file.py: a published model made usable by Drake, in a cache.

The converted mesh is read back by Drake (not by the converter) and compared with the
STL read here with numpy; the rewritten file is compared with its source element by
element."""

import struct
from pathlib import Path
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.geometry import ReadObjToTriangleSurfaceMesh
from pydrake.multibody.parsing import PackageMap

from tjhic_drake.arms.model_file import cache_dir, locate, prepared_model
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.models import MODELS_DIR, example_robot_data_dir

UR5 = "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
XARM = "package://example-robot-data/robots/xarm_description/urdf/xarm7.urdf"


@pytest.fixture
def packages():
    package_map = PackageMap.MakeEmpty()
    package_map.AddPackageXml(str(MODELS_DIR / "package.xml"))
    package_map.Add("example-robot-data", str(example_robot_data_dir()))
    return package_map


@pytest.fixture(autouse=True)
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("TJHIC_DRAKE_CACHE", str(tmp_path / "cache"))


def stl_triangles(path) -> np.ndarray:
    """(N, 3, 3) vertices of a binary STL: 80-byte header, count, 50 bytes a triangle."""
    data = path.read_bytes()
    (count,) = struct.unpack_from("<I", data, 80)
    records = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", 3),
                                                  ("v", "<f4", (3, 3)),
                                                  ("attr", "<u2")]),
                            count=count, offset=84)
    return records["v"].astype(float)


def area(triangles: np.ndarray) -> float:
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())


def test_stl_meshes_become_obj_with_the_same_surface(packages, tmp_path):
    """The xArm7's STL meshes: each OBJ, read by Drake, has the STL's area and bounding
    box (to float32 precision); the collision elements are gone, the visuals stay, and
    the world link the URDF welds itself to is dropped."""
    source = locate(XARM, packages, "arm.model")
    prepared = prepared_model(source, packages, False, [], "arm.model")
    assert prepared.is_relative_to(tmp_path / "cache")
    original, rewritten = ET.parse(source).getroot(), ET.parse(prepared).getroot()
    assert len(original.findall(".//collision")) > 0
    assert rewritten.findall(".//collision") == []
    assert len(rewritten.findall(".//visual")) == len(original.findall(".//visual"))
    assert "world" not in [link.get("name") for link in rewritten.iter("link")]
    assert all(j.find("parent").get("link") != "world" for j in rewritten.findall("joint"))
    checked = 0
    for before, after in zip(original.findall(".//visual//mesh"),
                             rewritten.findall(".//visual//mesh")):
        stl = locate(before.get("filename"), packages, "mesh")
        obj = after.get("filename")
        assert obj.startswith("file://") and obj.endswith(".obj")
        mesh = ReadObjToTriangleSurfaceMesh(obj[len("file://"):])
        vertices = np.array([mesh.vertex(i) for i in range(mesh.num_vertices())])
        triangles = stl_triangles(stl)
        assert mesh.total_area() == pytest.approx(area(triangles), rel=1e-5)
        np.testing.assert_allclose(vertices.min(axis=0), triangles.reshape(-1, 3).min(axis=0),
                                   atol=1e-6)
        np.testing.assert_allclose(vertices.max(axis=0), triangles.reshape(-1, 3).max(axis=0),
                                   atol=1e-6)
        checked += 1
    assert checked >= 7


def test_the_cache_is_keyed_by_what_the_file_was_made_from(packages, tmp_path):
    """Asking again returns the same file without rewriting it; another source text, or
    keeping the collision geometry, is another entry."""
    source = locate(UR5, packages, "arm.model")
    first = prepared_model(source, packages, False, [], "arm.model")
    stamp = first.stat().st_mtime_ns
    assert prepared_model(source, packages, False, [], "arm.model") == first
    assert first.stat().st_mtime_ns == stamp
    kept = prepared_model(source, packages, True, [], "arm.model")
    assert kept != first and ET.parse(kept).getroot().findall(".//collision")
    edited = tmp_path / "ur5_edited.urdf"
    edited.write_text(source.read_text().replace('effort="28.0"', 'effort="27.0"'))
    assert prepared_model(edited, packages, False, [], "arm.model") != first
    assert cache_dir() == tmp_path / "cache"


def test_an_edited_mesh_gets_a_new_entry_and_a_new_obj(packages, tmp_path):
    """The key covers the meshes too: a URDF whose STL is edited in place (another box)
    gets a new cache entry, whose OBJ has the new mesh's area; the old entry had the
    old one's (before, the cached OBJ was used with no message)."""
    trimesh = pytest.importorskip("trimesh")
    stl = tmp_path / "part.stl"
    trimesh.creation.box(extents=[0.1, 0.1, 0.1]).export(stl)
    urdf = tmp_path / "one_link.urdf"
    urdf.write_text('<robot name="r"><link name="a"><visual><geometry><mesh '
                    'filename="part.stl"/></geometry></visual></link></robot>')

    def obj_area(prepared):
        mesh = ET.parse(prepared).getroot().find(".//mesh").get("filename")
        return ReadObjToTriangleSurfaceMesh(mesh[len("file://"):]).total_area()

    first = prepared_model(urdf, packages, False, [], "arm.model")
    assert obj_area(first) == pytest.approx(6 * 0.1 ** 2)
    trimesh.creation.box(extents=[0.2, 0.1, 0.1]).export(stl)      # edited in place
    second = prepared_model(urdf, packages, False, [], "arm.model")
    assert second != first
    assert obj_area(second) == pytest.approx(2 * (0.02 + 0.02 + 0.01))


def test_package_and_file_errors_name_the_field(packages, tmp_path):
    with pytest.raises(ConfigurationError, match="arm.model.*no such file"):
        locate(str(tmp_path / "none.urdf"), packages, "arm.model")
    with pytest.raises(ConfigurationError, match="package 'nowhere' is not installed"):
        locate("package://nowhere/arm.urdf", packages, "arm.model")
    other = tmp_path / "other.urdf"
    other.write_text("<model/>")
    with pytest.raises(ConfigurationError, match="neither a URDF <robot>, an <sdf> nor an MJCF"):
        prepared_model(other, packages, False, [], "arm.model")
    missing_mesh = tmp_path / "missing_mesh.urdf"
    missing_mesh.write_text('<robot name="r"><link name="a"><visual><geometry>'
                            '<mesh filename="gone.stl"/></geometry></visual></link></robot>')
    with pytest.raises(ConfigurationError, match="its mesh 'gone.stl' does not exist"):
        prepared_model(missing_mesh, packages, False, [], "arm.model")


TWO_CARBONS = """<robot name="two">
  <material name="carbon_fiber"><color rgba="0.1 0.1 0.1 1"/></material>
  <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry>
    <material name="carbon_fiber"/></visual></link>
  <link name="arm"><visual><geometry><box size="0.1 0.1 0.1"/></geometry>
    <material name="carbon_fiber"><color rgba="0.8 0.2 0.2 1"/></material></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>"""


def test_a_material_defined_twice_keeps_its_first_colour(packages, tmp_path, caplog):
    """Drake refuses the file as published; the rewritten one parses, with a warning
    naming the material, and both links get the first colour (Drake's own illustration
    properties of the parsed geometry)."""
    from pydrake.geometry import Role, SceneGraph
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    source = tmp_path / "two.urdf"
    source.write_text(TWO_CARBONS)

    def colours(path):
        plant, scene_graph = MultibodyPlant(0.0), SceneGraph()
        plant.RegisterAsSourceForSceneGraph(scene_graph)
        Parser(plant).AddModels(str(path))
        inspector = scene_graph.model_inspector()
        return [inspector.GetIllustrationProperties(g).GetProperty("phong", "diffuse").rgba
                for g in inspector.GetAllGeometryIds(Role.kIllustration)]

    with pytest.raises(RuntimeError, match="previously defined"):
        colours(source)
    with caplog.at_level("WARNING", logger="tjhic_drake"):
        rewritten = prepared_model(source, packages, False, [], "arm.model")
    assert "material 'carbon_fiber' is defined again" in caplog.text
    for rgba in colours(rewritten):
        np.testing.assert_allclose(rgba, [0.1, 0.1, 0.1, 1.0])


def test_a_corrupt_entry_is_made_again_and_a_corrupt_stl_is_one_line(packages, tmp_path):
    """A cached model truncated on disk (its SHA-256 beside it no longer matches) is
    rewritten, not used; an STL that is not one is refused naming the mesh and the
    field; an unwritable TJHIC_DRAKE_CACHE is refused naming it, and with no cache given
    and no HOME a temporary cache is used, with one warning."""
    source = locate(UR5, packages, "arm.model")
    first = prepared_model(source, packages, False, [], "arm.model")
    good = first.read_bytes()
    first.write_bytes(good[: len(good) // 2])                  # a crash mid-copy, say
    again = prepared_model(source, packages, False, [], "arm.model")
    assert again == first and again.read_bytes() == good
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"solid nothing\nfacet garbage\n")
    urdf = tmp_path / "bad.urdf"
    urdf.write_text('<robot name="r"><link name="a"><visual><geometry><mesh '
                    'filename="bad.stl"/></geometry></visual></link></robot>')
    with pytest.raises(ConfigurationError, match="bad.stl' cannot be read as an STL"):
        prepared_model(urdf, packages, False, [], "arm.model")


def test_a_corrupt_cached_mesh_is_made_again_though_its_model_entry_is_whole(packages):
    """A converted OBJ edited on disk, its model's entry intact: the model entry is
    whole only when every mesh it points at is, so the OBJ is converted again (it was
    used as it was, and with keep_collision Drake failed on its convex hull, blaming
    the user's model file). The rebuilt OBJ has its STL's area again."""
    source = locate(UR5, packages, "arm.model")
    model = prepared_model(source, packages, True, [], "arm.model")
    obj = next(Path(m.get("filename")[len("file://"):])        # a converted STL
               for m in ET.parse(model).getroot().iter("mesh")
               if m.get("filename").startswith(f"file://{cache_dir() / 'meshes'}"))
    area_before = ReadObjToTriangleSurfaceMesh(str(obj)).total_area()
    good = obj.read_bytes()
    obj.write_text("garbage")
    again = prepared_model(source, packages, True, [], "arm.model")
    assert again == model and obj.read_bytes() == good
    assert ReadObjToTriangleSurfaceMesh(str(obj)).total_area() == area_before


@pytest.mark.parametrize("blocked", ["the entry's folder", "the models folder"])
def test_a_file_where_a_cache_folder_belongs_is_replaced(blocked, packages):
    """A file of the cache where an entry's folder (or models/ itself) belongs gave a
    raw FileExistsError or NotADirectoryError, exit 2: the entry is made again."""
    import shutil

    source = locate(UR5, packages, "arm.model")
    first = prepared_model(source, packages, False, [], "arm.model")
    good = first.read_bytes()
    folder = first.parent if blocked == "the entry's folder" else first.parent.parent
    shutil.rmtree(folder)
    folder.write_text("not a folder")
    again = prepared_model(source, packages, False, [], "arm.model")
    assert again == first and again.read_bytes() == good


def test_a_cache_that_cannot_be_written(monkeypatch, tmp_path, caplog):
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    monkeypatch.setenv("TJHIC_DRAKE_CACHE", str(blocked / "cache"))
    with pytest.raises(ConfigurationError, match="TJHIC_DRAKE_CACHE"):
        cache_dir()
    monkeypatch.delenv("TJHIC_DRAKE_CACHE")
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", "")
    with caplog.at_level("WARNING", logger="tjhic_drake"):
        folder = cache_dir()
    assert folder.name.startswith("tjhic_drake_cache_") and folder != Path("/.cache")
    assert "cannot be written" in caplog.text


def test_a_relative_or_home_cache_is_made_absolute(monkeypatch, tmp_path):
    """TJHIC_DRAKE_CACHE=relcache named its converted meshes by file://relcache/...,
    which Drake resolved against the model's folder, and blamed the user's model file;
    '~/cache' made a folder named '~'. The cache is an absolute folder now."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TJHIC_DRAKE_CACHE", "relcache")
    assert cache_dir() == tmp_path / "relcache" and cache_dir().is_absolute()
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("TJHIC_DRAKE_CACHE", "~/cache")
    assert cache_dir() == tmp_path / "home" / "cache"
    assert not (tmp_path / "~").exists()
