"""Measures the pad's effective contact stiffness by pressing it statically on the table.

Presses the eraser pad at 2-40 N on the table (the press rig of tjhic_drake.station.press_rig,
with a scenario's surface settings), and prints the penetration, the secant stiffness
F/δ at each force and the least-squares slope over all of them.

    python3 scripts/measure_pad_stiffness.py [--stiffness 10000] [--box] [--soft_surface]

--soft_surface presses the pad into a compliant surface layer instead
(surface.compliant: surface, docs/surfaces.md), whose spring is linear.
"""

import argparse
import sys

from tjhic_drake.station.contact_model import SurfaceConfig
from tjhic_drake.station.press_rig import BOX_TABLE_URL, TABLE_URL, PressRig, fit_stiffness
from tjhic_drake.run.scenario import Scenario


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stiffness", type=float, default=10000.0,
                        help="surface.stiffness to configure, N/m (default 10000)")
    parser.add_argument("--box", action="store_true",
                        help="press on the finite box table instead of the plane")
    parser.add_argument("--soft_surface", action="store_true",
                        help="the pad (1 MN/m) on a compliant surface layer "
                        "(surface.compliant: surface)")
    args = parser.parse_args()
    surface = SurfaceConfig(stiffness=args.stiffness,
                            compliant="surface" if args.soft_surface else "pad")
    surface.validate("surface")
    rig = PressRig(surface, Scenario().plant_config,
                   table_url=BOX_TABLE_URL if args.box else TABLE_URL)
    print(f"configured stiffness {args.stiffness:g} N/m; {surface.compliant} modulus "
          f"{rig.modulus:.1f} Pa; table {'box' if args.box else 'plane'}")
    print("  force (N) | penetration (mm) | secant F/δ (N/m) | off by")
    results = []
    for force in (2.0, 5.0, 10.0, 20.0, 30.0, 40.0):
        result, _ = rig.press(force - rig.moving_weight, duration=1.0)
        results.append(result)
        f = result.contact_force_W[2]
        secant = f / result.penetration
        print(f"  {f:9.3f} | {1000 * result.penetration:16.4f} | {secant:16.1f} | "
              f"{100 * (secant / args.stiffness - 1):+5.1f} %")
    slope, _ = fit_stiffness(results)
    print(f"least-squares slope over 2-40 N: {slope:.1f} N/m "
          f"({100 * (slope / args.stiffness - 1):+.1f} %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
