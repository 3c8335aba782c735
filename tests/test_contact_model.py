"""The pad's effective contact stiffness, measured by pressing it statically on the table."""

import re

import numpy as np
import pytest

from tjhic_drake.station.contact_model import (
    SurfaceConfig,
    pad_hydroelastic_modulus,
)
from tjhic_drake.errors import ConfigurationError
from tjhic_drake.station.press_rig import BOX_TABLE_URL, TABLE_URL, PressRig, fit_stiffness
from tjhic_drake.run.scenario import Scenario
from tjhic_drake.models import MODELS_DIR

PAD_SIZE = np.array([0.20, 0.15, 0.05])
# Contact forces (N) of the paper's operating range, 2-40 N.
FORCES = [2.0, 5.0, 10.0, 20.0, 30.0, 40.0]


@pytest.mark.parametrize("stiffness,table_url", [
    (10000.0, TABLE_URL), (20000.0, TABLE_URL), (10000.0, BOX_TABLE_URL)])
def test_pad_stiffness_from_static_presses(stiffness, table_url):
    """Press at 2-40 N, fit force against penetration: the slope and every secant F/δ
    are within 10 % of the configured stiffness (10000 N/m within 10 %), on the
    main scene's plane contact and on the finite box table."""
    rig = PressRig(SurfaceConfig(stiffness=stiffness), Scenario().plant_config,
                   table_url=table_url)
    results = []
    for force in FORCES:
        result, _ = rig.press(force - rig.moving_weight, duration=1.0)
        assert result.settled_speed < 1e-3  # static: < 1 mm/s
        # The rig is vertical and frictionless sideways: all of the push is normal force.
        np.testing.assert_allclose(result.contact_force_W[2], force, rtol=0.01)
        secant = result.contact_force_W[2] / result.penetration
        assert abs(secant - stiffness) < 0.10 * stiffness, (force, secant)
        results.append(result)
    slope, _ = fit_stiffness(results)
    assert abs(slope - stiffness) < 0.10 * stiffness, slope


def test_default_pad_model_holds_the_derived_modulus():
    """The modulus written in eraser_pad.sdf is the one derived for 10000 N/m at 20 N."""
    text = (MODELS_DIR / "eraser_pad" / "eraser_pad.sdf").read_text()
    (written,) = re.findall(r"<drake:hydroelastic_modulus>([0-9.eE+-]+)<", text)
    derived = pad_hydroelastic_modulus(10000.0, PAD_SIZE, 20.0)
    assert float(written) == pytest.approx(derived, rel=1e-6)


def test_too_soft_for_the_pad_says_what_would_work():
    with pytest.raises(ConfigurationError, match=r"at least \d+ N/m"):
        pad_hydroelastic_modulus(500.0, PAD_SIZE, 20.0)


def test_pressed_face_must_be_the_large_one():
    with pytest.raises(ConfigurationError, match="thinnest"):
        pad_hydroelastic_modulus(10000.0, [0.05, 0.15, 0.20])


def test_surface_config_validation_names_the_field():
    with pytest.raises(ConfigurationError, match="surface.mu_dynamic"):
        SurfaceConfig(mu_static=0.3, mu_dynamic=0.5).validate("surface")
    with pytest.raises(ConfigurationError, match="surface.height_offset"):
        SurfaceConfig(height_offset=1.0).validate("surface")
    for stiffness in (0.0, -5.0, float("nan")):
        with pytest.raises(ConfigurationError, match="surface.stiffness"):
            SurfaceConfig(stiffness=stiffness).validate("surface")


def test_too_soft_for_the_task_s_force():
    """The depth rule uses the task's largest |F_d| when it exceeds reference_force:
    40 N on 1000 N/m would press the 50 mm pad 40 mm deep."""
    pad_hydroelastic_modulus(1000.0, PAD_SIZE, 20.0, largest_force=15.0)  # 20 N rules
    with pytest.raises(ConfigurationError, match=r"40 N \(the task's largest \|F_d\|\)"):
        pad_hydroelastic_modulus(1000.0, PAD_SIZE, 20.0, largest_force=40.0)
