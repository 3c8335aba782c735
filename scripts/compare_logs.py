"""The largest sample-by-sample difference of every signal between two runs' logs.

    python3 scripts/compare_logs.py out/a/log.npz out/b/log.npz [--signals tau_command q]

Both logs must share their sample times over the shorter one (same logging period and
start); prints, per signal, max |a − b| over that span. Used to show that a change left
the control unchanged (docs/performance.md: the torque against an earlier revision).
"""

import argparse
import sys

import numpy as np

from tjhic_drake.run.signal_log import load_log


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--signals", nargs="*", default=None,
                        help="signals to compare (default: every signal both logs hold)")
    args = parser.parse_args()
    try:
        a, _ = load_log(args.a)
        b, _ = load_log(args.b)
    except (OSError, ValueError, KeyError) as e:
        print(f"error: cannot read the logs: {e}", file=sys.stderr)
        return 2
    n = min(a["t"].size, b["t"].size)
    if n == 0 or not np.array_equal(a["t"][:n], b["t"][:n]):
        print("error: the logs do not share their sample times (logging.period and "
              "start must match)", file=sys.stderr)
        return 2
    names = args.signals or [name for name in a if name in b and name != "t"]
    print(f"over {n} samples, t = {a['t'][0]:g} to {a['t'][n - 1]:g} s:")
    for name in names:
        if name not in a or name not in b:
            print(f"error: signal {name!r} is not in both logs", file=sys.stderr)
            return 2
        print(f"  {name:12s} max |a − b| = {np.max(np.abs(a[name][:n] - b[name][:n])):.3e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
