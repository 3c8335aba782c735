"""log.npz names every column, and scripts/export_log.py writes it as one CSV table:
read back here with the csv module, every value equals the log's, every column named."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

from test_metrics import synthetic_log
from tjhic_drake.run.signal_log import component_names, load_log, save_log

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "export_log.py"


def test_every_column_is_named_and_the_csv_holds_the_log(tmp_path):
    log = synthetic_log()
    log["q"] = log["tau_applied"] * 0.1
    log["v"] = np.zeros_like(log["q"])
    path = save_log(log, tmp_path / "log.npz")
    signals, meta = load_log(path)
    assert meta["F_e"]["components"] == ["f_x", "f_y", "f_z", "τ_x", "τ_y", "τ_z"]
    assert meta["X"]["components"][:4] == ["p_x", "p_y", "p_z", "n_x"]
    assert meta["X"]["components"][-1] == "a_z"
    assert meta["q"]["components"] == [f"q{i}" for i in range(1, 8)]
    for name, values in signals.items():
        if name != "t":
            assert len(meta[name]["components"]) == values.shape[1], name
    run = subprocess.run([sys.executable, str(SCRIPT), str(path), "--csv"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(tmp_path / "log.csv", newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, units, data = rows[0], rows[1], np.array(rows[2:], dtype=float)
    assert header[0] == "t" and units[0] == "s"
    assert "F_e.f_z" in header and "q.q3" in header and "X.a_z" in header
    assert data.shape == (log["t"].size, len(header))
    np.testing.assert_array_equal(data[:, 0], log["t"])
    column = header.index("f_contact.f_z")
    np.testing.assert_array_equal(data[:, column], log["f_contact"][:, 2])
    assert component_names("y_err", 8) == ["ỹ_x", "ỹ_y", "ỹ_z", "ỹ_α", "ỹ_β", "ỹ_γ",
                                          "ỹ_z1", "ỹ_z2"]


def test_a_file_that_is_not_a_log_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "log.npz"
    bad.write_text("not a log")
    run = subprocess.run([sys.executable, str(SCRIPT), str(bad), "--csv"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and run.stderr.count("\n") == 1
    assert "is not a run's log.npz" in run.stderr
