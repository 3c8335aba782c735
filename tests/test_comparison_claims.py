"""The claims' verdicts of docs/comparison.md (scripts/comparison_claims.py) follow the
rules they state, on tables made here: the same text cannot come out of other data."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

from comparison_claims import KINDS, claim_a, claim_b, claim_c  # noqa: E402

NAMES = {k: k for k in KINDS}
CASES = ("simulation_surface_cleaning", "experiment_force_regulation",
         "experiment_surface_cleaning", "stiffness_10000", "mass_0.8", "mass_1.2",
         "singular_path")


def table(changes=None):
    row = {"status": "completed", "force_error_steady_rms_N": 0.01,
           "force_error_moving_rms_N": 0.02,
           "position_error_max_m": 1e-4, "posture_error_max_rad": 1e-4,
           "torque_peak_Nm": 30.0, "sigma_min_min": 0.013}
    out = {case: {kind: dict(row) for kind in KINDS} for case in CASES}
    for (case, kind, key), value in (changes or {}).items():
        out[case][kind][key] = value
    return out


def test_claim_a_follows_its_rule():
    assert "**Supported.**" in claim_a(table(), NAMES)[0]
    worse = table({("singular_path", "tjhic", "torque_peak_Nm"): 60.0})
    assert "**Partly supported.**" in claim_a(worse, NAMES)[0]
    failed = table({("singular_path", "tjhic", "status"): "aborted"})
    assert "**Not supported**" in claim_a(failed, NAMES)[0]


def test_claim_b_follows_its_rule():
    assert "**Supported.**" in claim_b(table(), NAMES)[0]
    moved = table({("mass_1.2", "tjhic", "force_error_moving_rms_N"): 0.2})
    assert "**Not supported**" in claim_b(moved, NAMES)[0]
    model_better = table({("mass_1.2", "tjhic", "force_error_moving_rms_N"): 0.05})
    assert "**Supported for TJ-HIC**" in claim_b(model_better, NAMES)[0]


def test_claim_c_follows_its_rule():
    assert "**Supported**" in claim_c(table(), NAMES)[0]
    loose = table({("experiment_surface_cleaning", "tjhic", "posture_error_max_rad"): 2e-3})
    assert "**Not supported**" in claim_c(loose, NAMES)[0]
