"""The compliant surface (surface.compliant: surface): a soft layer in strips of their own
stiffness under a stiff compliant pad, checked against Hooke's law by static presses."""

import numpy as np
import pytest
from pydrake.geometry import Role

from tjhic_drake.errors import ConfigurationError
from tjhic_drake.run.checks import check_surface_carries_the_task
from tjhic_drake.run.cli import DIAGRAMS_DIR
from tjhic_drake.run.scenario import Scenario, load_scenario
from tjhic_drake.station.contact_model import (
    PAD_STIFFNESS_RATIO,
    SurfaceConfig,
    SurfaceMaterial,
    layer_hydroelastic_modulus,
)
from tjhic_drake.station.make_station import make_station
from tjhic_drake.station.press_rig import PressRig

PAD_SIZE = np.array([0.20, 0.15, 0.05])
#: the pad's half length along the press rig's y axis (its 0.15 m side), m
PAD_HALF_Y = 0.075
MAIN = DIAGRAMS_DIR / "simulation_surface_cleaning.scenario.yaml"


def _main(text: str):
    """The paper's main scenario with the fields of ``text`` (YAML) over it."""
    return load_scenario(MAIN, "simulation_surface_cleaning", text)


def _frictionless(**fields) -> SurfaceConfig:
    """A compliant surface without friction: the rig's ram is vertical, and with
    friction the soft layer's grip on the pad's sides carries part of the load (the
    pad creeps down for seconds; docs/surfaces.md)."""
    surface = SurfaceConfig(compliant="surface", mu_static=0.0, mu_dynamic=0.0, **fields)
    surface.validate("surface")
    return surface


@pytest.mark.parametrize("stiffness", [1000.0, 10000.0, 100000.0])
def test_a_compliant_surface_is_a_linear_spring_of_its_stiffness(stiffness):
    """Presses at 10, 20 and 40 N (40 mm deep on 1 kN/m): F/δ is the configured
    stiffness within 0.5 % at every force, the layer and the pad in series (Hooke's law:
    the stiffness is the surface's, not only at a reference force)."""
    rig = PressRig(_frictionless(stiffness=stiffness), Scenario().plant_config)
    for force in (10.0, 20.0, 40.0):
        result, _ = rig.press(force - rig.moving_weight, duration=3.0)
        assert result.settled_speed < 1e-4
        np.testing.assert_allclose(result.contact_force_W[2], force, rtol=1e-3)
        secant = result.contact_force_W[2] / result.penetration
        assert secant == pytest.approx(stiffness, rel=0.005), (force, secant)


def test_a_layer_narrower_than_it_is_thick_keeps_its_stiffness():
    """A 0.25 m wide, 0.4 m thick layer: Drake's box field depth is then half its width,
    not of its thickness (SurfaceConfig.strip_field_depth); F/δ at 20 N is still the
    configured 10 kN/m within 0.5 %."""
    rig = PressRig(_frictionless(stiffness=10000.0, layer_size=[0.25, 0.8],
                                 layer_thickness=0.4), Scenario().plant_config)
    result, _ = rig.press(20.0 - rig.moving_weight, duration=2.0)
    secant = result.contact_force_W[2] / result.penetration
    assert secant == pytest.approx(10000.0, rel=0.005), secant


@pytest.mark.parametrize("fraction", [0.25, 0.5])
def test_a_pad_across_a_seam_meets_the_two_strips_in_parallel(fraction):
    """The pad pressed across the seam of 10 and 30 kN/m with ``fraction`` of its face
    on the stiff strip: F/δ = (1 − a) K_1 + a K_2 (two springs side by side) within 2 %
    (the strips' own field dips within δ, 1 mm here, of the seam's faces)."""
    soft, stiff = 10000.0, 30000.0
    seam = PAD_HALF_Y - 2 * PAD_HALF_Y * fraction
    surface = _frictionless(stiffness=soft,
                            materials=[SurfaceMaterial(start=seam, stiffness=stiff)])
    rig = PressRig(surface, Scenario().plant_config)
    result, _ = rig.press(20.0 - rig.moving_weight, duration=2.0)
    secant = result.contact_force_W[2] / result.penetration
    expected = (1 - fraction) * soft + fraction * stiff
    assert secant == pytest.approx(expected, rel=0.02), (secant, expected)


def test_the_layer_s_modulus_puts_the_pad_in_series():
    """E_s H_s⁻¹ w l = K_s with 1 / K = 1 / K_s + 1 / K_pad (module docstring)."""
    K, K_pad, H = 10000.0, 1.0e6, 0.1
    E = layer_hydroelastic_modulus(K, PAD_SIZE, H, 20.0, pad_stiffness=K_pad)
    K_s = E * PAD_SIZE[0] * PAD_SIZE[1] / H
    assert 1 / (1 / K_s + 1 / K_pad) == pytest.approx(K, rel=1e-12)


def test_the_station_draws_and_collides_one_box_per_strip_and_not_the_table():
    """A two-strip surface: the table body gets two compliant collision boxes and two
    coloured skins, and the pad is filtered out of contact with the table's own plane."""
    scenario = _main("{surface: {compliant: surface, materials: "
                     "[{start: 0.1, stiffness: 30000.0}]}}")
    station = make_station(scenario.station_scenario())
    plant = station.GetSubsystemByName("plant")
    scene_graph = station.GetSubsystemByName("scene_graph")
    inspector = scene_graph.model_inspector()
    table = plant.GetBodyByName("table_top")
    names = {inspector.GetName(g) for g in plant.GetCollisionGeometriesForBody(table)}
    assert {"table::compliant_layer_0", "table::compliant_layer_1"} <= names
    frame = plant.GetBodyFrameIdOrThrow(table.index())
    visual = {inspector.GetName(g) for g in inspector.GetGeometries(frame, Role.kIllustration)}
    assert {"table::compliant_layer_0", "table::compliant_layer_1"} <= visual
    (pad,) = plant.GetCollisionGeometriesForBody(plant.GetBodyByName("pad"))
    plane = [g for g in plant.GetCollisionGeometriesForBody(table)
             if "compliant_layer" not in inspector.GetName(g)]
    assert plane and all(inspector.CollisionFiltered(pad, g) for g in plane)
    assert not any(inspector.CollisionFiltered(pad, g)
                   for g in plant.GetCollisionGeometriesForBody(table) if g not in plane)


@pytest.mark.parametrize("override,field,says", [
    ("{materials: [{start: 0.1, stiffness: 30000.0}]}", "surface.materials",
     "compliant: surface"),
    ("{compliant: surface, materials: [{start: 0.5, stiffness: 30000.0}]}",
     "surface.materials[0].start", "layer"),
    ("{compliant: surface, materials: [{start: 0.1, stiffness: 3e4}, "
     "{start: 0.0, stiffness: 3e3}]}", "surface.materials[*].start", "increase"),
    ("{compliant: surface, materials: [{start: 0.1, stiffness: -1.0}]}",
     "surface.materials[0].stiffness", "positive"),
    ("{compliant: foam}", "surface.compliant", "pad"),
    ("{compliant: surface, layer_size: [0.6]}", "surface.layer_size", "2"),
    ("{compliant: surface, pad_stiffness: 0.0}", "surface.pad_stiffness", "positive"),
    ("{compliant: surface, materials: [{start: 0.4, stiffness: 3e4}]}",
     "surface.materials[0].start", "edge"),
    ("{shape: sphere}", "surface.shape", "compliant: surface"),
    ("{compliant: surface, shape: cone}", "surface.shape", "sphere"),
    ("{compliant: surface, shape: sphere, materials: [{start: 0.1, stiffness: 3e4}]}",
     "surface.materials", "strips of a plane"),
    ("{compliant: surface, shape: cylinder, cylinder_axis: z}", "surface.cylinder_axis",
     "y"),
    ("{compliant: surface, shape: sphere, radius: 0.0}", "surface.radius", "positive"),
    ("{compliant: surface, shape: cylinder, cylinder_length: -1.0}",
     "surface.cylinder_length", "positive"),
    ("{compliant: surface, shape: sphere, crown: [0.1]}", "surface.crown", "2"),
])
def test_a_bad_compliant_surface_is_refused_naming_its_field(override, field, says):
    with pytest.raises(ConfigurationError) as raised:
        _main("{surface: " + override + "}")
    message = str(raised.value)
    assert message.startswith(field) and says in message, message


def test_a_layer_too_soft_or_too_stiff_for_the_task_names_the_strip():
    """40 N would press a 1 kN/m strip 40 mm into a 0.05 m layer (more than 80 % of its
    half thickness): refused naming the strip and the thickness that would carry it;
    a strip stiffer than surface.pad_stiffness / PAD_STIFFNESS_RATIO is refused too."""
    scenario = _main("{desired_force: -40.0, surface: {compliant: surface, "
                     "layer_thickness: 0.05, materials: [{start: 0.1, stiffness: 1000.0}]}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.materials\[0\]\.stiffness"
                                                 r".*layer_thickness of at least 0\.1"):
        check_surface_carries_the_task(scenario)
    # a pad too soft for the task's force, named as the pad's stiffness
    scenario = _main("{desired_force: -40.0, surface: {compliant: surface, stiffness: "
                     "100.0, pad_stiffness: 1500.0, layer_thickness: 1.2}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.pad_stiffness = 1500"):
        check_surface_carries_the_task(scenario)
    stiff = 1.0e6 / PAD_STIFFNESS_RATIO * 2
    scenario = _main(f"{{surface: {{compliant: surface, stiffness: {stiff}}}}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.stiffness.*pad_stiffness"):
        check_surface_carries_the_task(scenario)


@pytest.mark.parametrize("name", ["surfaces_plane", "surfaces_plane_variants",
                                  "surfaces_seam"])
def test_every_point_of_the_surface_studies_carries_its_task(name):
    """docs/surfaces.md's studies: every point resolves to a scenario on the compliant
    surface whose layer carries the point's largest |F_d| (the too-soft rule), the
    seam's with two strips."""
    from pydrake.common.yaml import yaml_load_typed

    from tjhic_drake.studies.study_config import load_study

    study = load_study(MAIN.parent.parent / "scripts" / "studies" / f"{name}.study.yaml")
    assert len(study.points) >= 12
    for point in study.points:
        scenario = yaml_load_typed(schema=Scenario, data=point.scenario_yaml)
        assert scenario.surface.compliant == "surface"
        assert len(scenario.surface.strips()) == (2 if name == "surfaces_seam" else 1)
        check_surface_carries_the_task(scenario)


# --- curved shapes (station/surface_shapes.py) ---------------------------------------


@pytest.mark.parametrize("shape,axis,tolerance", [
    ("cylinder", "x", 0.015), ("cylinder", "y", 0.015), ("sphere", "y", 0.035)])
def test_a_shape_s_crown_pressed_meets_its_closed_form(shape, axis, tolerance):
    """The pad's face on a 10 kN/m cylinder's or sphere's crown (R 0.3 m), at 5, 20 and
    40 N: the depth is the one at which κ V(δ) = F (surface_shapes' overlap volume of a
    cap or a segment) within ``tolerance`` (Drake's tessellated crown lies a sagitta
    lower), and F / δ is the configured secant stiffness at the reference force."""
    from tjhic_drake.station.surface_shapes import depth_at, shape_foundation

    surface = _frictionless(shape=shape, cylinder_axis=axis, stiffness=10000.0)
    rig = PressRig(surface, Scenario().plant_config)
    kappa = shape_foundation(surface, PAD_SIZE)
    for force in (5.0, 20.0, 40.0):
        result, _ = rig.press(force - rig.moving_weight, duration=1.0)
        assert result.settled_speed < 1e-4
        expected = depth_at(surface, PAD_SIZE, result.contact_force_W[2], kappa)
        assert result.penetration == pytest.approx(expected, rel=tolerance), force
        if force == surface.reference_force:
            secant = result.contact_force_W[2] / result.penetration
            assert secant == pytest.approx(surface.stiffness, rel=tolerance)


@pytest.mark.parametrize("shape", ["sphere", "cylinder"])
def test_the_overlap_volume_is_the_integral_of_the_depth_under_the_face(shape):
    """surface_shapes.overlap_volume against a numerical integral of the depth of the
    shape below the plane of the pad's face, over a fine grid of the face."""
    from tjhic_drake.station.surface_shapes import overlap_volume

    surface = SurfaceConfig(compliant="surface", shape=shape, cylinder_axis="y")
    R, depth = surface.radius, 0.004
    x = np.linspace(-0.1, 0.1, 2001)          # the pad's 0.20 side (across the axis)
    y = np.linspace(-0.075, 0.075, 1501)      # its 0.15 side (along the axis)
    X, Y = np.meshgrid(x, y)
    rho2 = X ** 2 + Y ** 2 if shape == "sphere" else X ** 2
    top = np.sqrt(np.maximum(R ** 2 - rho2, 0.0)) - (R - depth)   # height above the face
    integral = np.trapezoid(np.trapezoid(np.maximum(top, 0.0), x, axis=1), y)
    assert overlap_volume(surface, PAD_SIZE, depth) == pytest.approx(integral, rel=1e-3)


@pytest.mark.parametrize("axis,direction", [("x", [1.0, 0.0, 0.0]),
                                            ("y", [0.0, -1.0, 0.0])])
def test_the_station_draws_and_collides_the_shape_on_the_table(axis, direction):
    """The cylinder on the table body: Drake's cylinder axis (its frame's z) along the
    surface's x or y, its centre R below the crown, drawn (the table's top and it)."""
    scenario = _main("{surface: {compliant: surface, shape: cylinder, cylinder_axis: "
                     f"{axis}, crown: [-0.15, 0.0]}}}}")
    station = make_station(scenario.station_scenario())
    plant = station.GetSubsystemByName("plant")
    inspector = station.GetSubsystemByName("scene_graph").model_inspector()
    table = plant.GetBodyByName("table_top")
    (cylinder,) = [g for g in plant.GetCollisionGeometriesForBody(table)
                   if inspector.GetName(g) == "table::cylinder"]
    X_TG = inspector.GetPoseInFrame(cylinder)
    np.testing.assert_allclose(X_TG.rotation().col(2), direction, atol=1e-12)
    np.testing.assert_allclose(X_TG.translation(), [-0.15, 0.0, -0.3], atol=1e-12)
    assert len(plant.GetVisualGeometriesForBody(table)) == 2


def test_a_shape_too_soft_for_the_pad_s_face_names_the_stiffness():
    """3 kN/m on a sphere of R 0.3 m at 20 N: a patch 126 mm wide, beyond 80 % of the
    pad's 150 mm, is refused naming surface.stiffness before anything runs."""
    scenario = _main("{surface: {compliant: surface, shape: sphere, stiffness: 3000.0}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.stiffness = 3000.*126 mm"):
        check_surface_carries_the_task(scenario)


def _box_obj(path, size=(0.4, 0.4, 0.1), drop_face: bool = False):
    """A closed box's OBJ (8 vertices, 12 triangles, outward), top at z = size[2];
    with ``drop_face``, one triangle left out (an open surface)."""
    x, y, z = size[0] / 2, size[1] / 2, size[2]
    corners = [(sx * x, sy * y, sz) for sz in (0.0, z) for sy in (-1, 1) for sx in (-1, 1)]
    quads = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3),
             (2, 4, 8, 6)]
    triangles = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    if drop_face:
        triangles = triangles[:-1]
    path.write_text("".join(f"v {cx} {cy} {cz}\n" for cx, cy, cz in corners)
                    + "".join(f"f {a} {b} {c}\n" for a, b, c in triangles))
    return path


def test_a_closed_mesh_under_the_pad_is_the_table_s_spring(tmp_path):
    """A box as an OBJ mesh surface (shape: mesh, the compliant pad), pressed on its
    flat top at the reference force, 20 N: F/δ is what the pad gives on the shipped box
    table (a Drake Box) within 0.3 %, and the configured 10 kN/m within 2 % (1.1 % on
    that table, 0.8 % on the plane: the pad's force law, contact_model)."""
    from tjhic_drake.station.press_rig import BOX_TABLE_URL

    mesh = _box_obj(tmp_path / "box.obj")
    secants = []
    for surface, table in (
            (SurfaceConfig(shape="mesh", mesh=str(mesh)), None),
            (SurfaceConfig(), BOX_TABLE_URL)):
        surface.stiffness, surface.mu_static, surface.mu_dynamic = 10000.0, 0.0, 0.0
        surface.validate("surface")
        rig = (PressRig(surface, Scenario().plant_config) if table is None else
               PressRig(surface, Scenario().plant_config, table_url=table))
        result, _ = rig.press(20.0 - rig.moving_weight, duration=2.0)
        assert result.settled_speed < 1e-4
        secants.append(result.contact_force_W[2] / result.penetration)
    assert secants[0] == pytest.approx(secants[1], rel=0.003), secants
    assert secants[0] == pytest.approx(10000.0, rel=0.02), secants


def test_an_open_or_missing_mesh_is_refused_naming_surface_mesh(tmp_path):
    """An OBJ with one triangle left out has 3 edges on one face only: refused before
    anything runs, naming surface.mesh and an edge; a missing file and a mesh with a
    compliant surface are refused too."""
    open_mesh = _box_obj(tmp_path / "open.obj", drop_face=True)
    scenario = _main(f"{{surface: {{shape: mesh, mesh: '{open_mesh}'}}}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.mesh.*not a closed surface: "
                                                 r"3 of its 18 edges"):
        check_surface_carries_the_task(scenario)
    scenario = _main(f"{{surface: {{shape: mesh, mesh: '{tmp_path / 'none.obj'}'}}}}")
    with pytest.raises(ConfigurationError, match=r"^surface\.mesh"):
        check_surface_carries_the_task(scenario)
    with pytest.raises(ConfigurationError, match=r"^surface\.shape.*compliant: pad"):
        _main(f"{{surface: {{shape: mesh, compliant: surface, mesh: '{open_mesh}'}}}}")


@pytest.mark.parametrize("name", ["surfaces_plane", "surfaces_seam"])
def test_the_surface_studies_paths_stay_on_their_surfaces(name):
    """Every point of docs/surfaces.md's studies passes the model checks: the pad's face
    on the compliant layer at every waypoint (checks._check_surface_under_the_path), on
    each arm's own model."""
    from pydrake.common.yaml import yaml_load_typed

    from tjhic_drake.run.checks import check_scenario_against_arm
    from tjhic_drake.run.execute import task_frame
    from tjhic_drake.studies.study_config import load_study

    study = load_study(MAIN.parent.parent / "scripts" / "studies" / f"{name}.study.yaml")
    arms = {}
    for point in study.points:
        scenario = yaml_load_typed(schema=Scenario, data=point.scenario_yaml)
        key = point.fields.get("case")
        if key not in arms:
            arm = scenario.arm_model()
            arms[key] = (arm, task_frame(scenario, arm))
        check_scenario_against_arm(scenario, *arms[key])


@pytest.mark.parametrize("override,field", [
    ("{compliant: surface, layer_size: [0.05, 0.05]}", "surface.layer_size"),
    ("{compliant: surface, shape: sphere, crown: [5.0, 5.0]}", "surface.crown"),
    ("{compliant: surface, shape: cylinder, crown: [-0.15, 0.0], cylinder_length: 0.05}",
     "surface.cylinder_length"),
    ("{compliant: surface, shape: cylinder, cylinder_axis: x, crown: [-0.15, 0.3]}",
     "surface.crown"),
])
def test_a_surface_the_pad_never_reaches_is_refused_naming_its_field(override, field):
    """The table's own geometry is out of the pad's contact with a surface the station
    builds, so a layer, a shape or a crown away from the path would leave the pad pressing
    nothing: refused before anything runs, naming the field and the waypoint."""
    from tjhic_drake.run.checks import check_scenario_against_arm
    from tjhic_drake.run.execute import task_frame

    scenario = _main("{surface: " + override + "}")
    arm = scenario.arm_model()
    with pytest.raises(ConfigurationError, match="^" + field.replace(".", r"\.")
                       + r".*task\.waypoints\[0\]"):
        check_scenario_against_arm(scenario, arm, task_frame(scenario, arm))


@pytest.mark.parametrize("defect,says", [
    ("flip_all", "wound inward"), ("flip_one", "wound inconsistently"),
    ("short_vertex", "a vertex needs x, y and z")])
def test_a_mesh_wound_wrong_or_malformed_is_refused(tmp_path, defect, says):
    """Drake takes a rigid mesh's normals from its winding: an inward box (every face
    reversed), one face reversed, and a vertex of two coordinates are refused in one
    line naming surface.mesh (read_closed_obj)."""
    from tjhic_drake.station.surface_shapes import read_closed_obj

    lines = _box_obj(tmp_path / "box.obj").read_text().splitlines()
    faces = [i for i, line in enumerate(lines) if line.startswith("f")]
    flip = (lambda line: "f " + " ".join(reversed(line.split()[1:])))
    if defect == "flip_all":
        lines = [flip(line) if i in faces else line for i, line in enumerate(lines)]
    elif defect == "flip_one":
        lines[faces[0]] = flip(lines[faces[0]])
    else:
        lines[0] = "v 0.0 0.0"
    (tmp_path / "bad.obj").write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigurationError, match=r"^surface\.mesh") as raised:
        read_closed_obj(tmp_path / "bad.obj")
    assert says in str(raised.value)
