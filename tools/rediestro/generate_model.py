#!/usr/bin/env python3
"""Generate models/rediestro/rediestro.sdf from models/rediestro/rediestro.yaml.

From the repository root, with ``tools`` on the module path (tools/rediestro/README.md):

    PYTHONPATH=tools python3 -m rediestro.generate_model          # (re)write the SDF file
    PYTHONPATH=tools python3 -m rediestro.generate_model --check  # exit 1 if out of date

All logic lives in rediestro.dh_robot (load_dh_robot, make_sdf_text).
"""

import argparse
import difflib
import sys
from pathlib import Path

from rediestro.dh_robot import DhRobotDataError, load_dh_robot, make_sdf_text

MODEL_DIR = Path(__file__).resolve().parents[2] / "models" / "rediestro"
YAML_PATH = MODEL_DIR / "rediestro.yaml"
SDF_PATH = MODEL_DIR / "rediestro.sdf"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="do not write; fail if the committed SDFormat file differs")
    parser.add_argument("--yaml", type=Path, default=YAML_PATH, help="robot data")
    parser.add_argument("--sdf", type=Path, default=SDF_PATH, help="model file")
    args = parser.parse_args()
    try:
        text = make_sdf_text(load_dh_robot(args.yaml))
    except DhRobotDataError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.check:
        old = args.sdf.read_text() if args.sdf.exists() else ""
        if old == text:
            print(f"{args.sdf} is up to date with {args.yaml}")
            return 0
        diff = difflib.unified_diff(old.splitlines(), text.splitlines(),
                                    str(args.sdf), "regenerated", lineterm="", n=1)
        print("\n".join(list(diff)[:40]), file=sys.stderr)
        print(f"error: {args.sdf} is out of date with {args.yaml}; run"
              " `PYTHONPATH=tools python3 -m rediestro.generate_model` (without --check)"
              " to regenerate it", file=sys.stderr)
        return 1
    args.sdf.write_text(text)
    print(f"wrote {args.sdf}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
