"""A run's log.npz as one CSV table: a column ``t`` and one per component of every
signal, named ``signal.component`` (``F_e.f_z``, ``q.q3``; tjhic_drake.run.signal_log),
with a second header row of units. Written whole or not at all.

    python3 scripts/export_log.py out/simulation_surface_cleaning/log.npz --csv
    python3 scripts/export_log.py LOG.npz --csv --out table.csv
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from tjhic_drake.atomic_files import write_atomically
from tjhic_drake.run.signal_log import component_names, load_log


def export_csv(log_path: Path, out: Path) -> Path:
    """Writes the CSV of ``log_path`` to ``out`` (module docstring)."""
    signals, meta = load_log(log_path)
    names, units, columns = ["t"], ["s"], [signals["t"].reshape(-1, 1)]
    for name, values in signals.items():
        if name == "t":
            continue
        parts = meta.get(name, {}).get("components") or component_names(
            name, values.shape[1])
        names += [f"{name}.{part}" for part in parts]
        units += [meta.get(name, {}).get("units", "")] * values.shape[1]
        columns.append(values)
    table = np.hstack(columns)

    def write(tmp: Path) -> None:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            writer = csv.writer(f)
            writer.writerow(names)
            writer.writerow(units)
            writer.writerows(table.tolist())
    return write_atomically(out, write)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("log", type=Path, help="a run's log.npz")
    parser.add_argument("--csv", action="store_true", required=True,
                        help="write the CSV table (the only format)")
    parser.add_argument("--out", type=Path, help="the CSV file (default: LOG with .csv)")
    args = parser.parse_args(argv)
    if not args.log.is_file():
        print(f"error: {args.log}: no such log file; give a run's log.npz", file=sys.stderr)
        return 2
    try:
        out = export_csv(args.log, args.out or args.log.with_suffix(".csv"))
    except (OSError, ValueError, KeyError) as e:
        print(f"error: {args.log}: is not a run's log.npz ({type(e).__name__}: {e})",
              file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
