"""The claims' verdicts of docs/comparison.md (scripts/comparison_claims.py) follow the
rules they state, on tables made here: the same text cannot come out of other data."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

from comparison_claims import KINDS, claim_a, claim_b, claim_c  # noqa: E402

NAMES = {k: k for k in KINDS + ("impedance_plain",)}
TITLES = {"1kHz": "1 kHz", "500Hz": "500 Hz"}
CASES = ("simulation_surface_cleaning", "experiment_force_regulation",
         "experiment_surface_cleaning", "stiffness_10000", "mass_0.8", "mass_1.2",
         "singular_path", "augmented_singular_path")


def table(changes=None):
    """table[rate][case][kind]; ``changes``: (rate, case, kind, key) → value."""
    row = {"status": "completed", "force_error_steady_rms_N": 0.01,
           "force_error_moving_rms_N": 0.02,
           "position_error_max_m": 1e-4, "posture_error_max_rad": 1e-4,
           "torque_peak_Nm": 30.0, "sigma_min_min": 0.013, "sigma_min_e_min": 1e-4,
           "torque_saturated_fraction": 0.0}
    out = {rate: {case: {kind: dict(row) for kind in KINDS} for case in CASES}
           for rate in TITLES}
    for rate in TITLES:
        for case in ("stiffness_10000", "mass_0.8", "mass_1.2"):
            out[rate][case]["impedance_plain"] = dict(row)
    for (rate, case, kind, key), value in (changes or {}).items():
        out[rate][case][kind][key] = value
    return out


def test_claim_a_follows_its_rule():
    assert "**Supported.**" in claim_a(table(), NAMES, TITLES)[0]
    worse = table({("1kHz", "singular_path", "tjhic", "torque_peak_Nm"): 60.0})
    assert "**Partly supported.**" in claim_a(worse, NAMES, TITLES)[0]
    saturated = table({("1kHz", "singular_path", "tjhic", "torque_saturated_fraction"):
                       0.1})
    assert "saturated" in claim_a(saturated, NAMES, TITLES)[0]
    assert "**Not supported**" in claim_a(saturated, NAMES, TITLES)[0]
    failed = table({("1kHz", "singular_path", "tjhic", "status"): "aborted"})
    assert "**Not supported**" in claim_a(failed, NAMES, TITLES)[0]
    # The augmented-only path is reported, not judged: it cannot change the verdict.
    augmented = table({("1kHz", "augmented_singular_path", "tjhic", "torque_peak_Nm"):
                       90.0})
    assert "**Supported.**" in claim_a(augmented, NAMES, TITLES)[0]


def test_claim_b_follows_its_rules():
    # Nothing moves: TJ-HIC robust, and nothing singles out a cause.
    assert "**Supported for TJ-HIC**" in claim_b(table(), NAMES, TITLES)[0]
    moved = table({("1kHz", "mass_1.2", "tjhic", "force_error_moving_rms_N"): 0.2})
    assert "**Not supported**" in claim_b(moved, NAMES, TITLES)[0]
    # The plain impedance moves, the one with the integral does not: integral action.
    integral = table({("1kHz", "mass_1.2", "impedance_plain",
                       "force_error_moving_rms_N"): 5.0})
    assert "**Restated" in claim_b(integral, NAMES, TITLES)[0]
    # TJ-HIC moves much less than the full-model kinds with the integral: g(q) only.
    gravity = table({("1kHz", "mass_1.2", "osc", "force_error_moving_rms_N"): 0.2,
                     ("1kHz", "mass_1.2", "impedance", "force_error_moving_rms_N"): 0.2})
    assert "**Supported.**" in claim_b(gravity, NAMES, TITLES)[0]


def test_claim_c_follows_its_rule():
    assert "**Supported**" in claim_c(table()["1kHz"], NAMES)[0]
    loose = table({("1kHz", "experiment_surface_cleaning", "tjhic",
                    "posture_error_max_rad"): 2e-3})
    assert "**Not supported**" in claim_c(loose["1kHz"], NAMES)[0]
