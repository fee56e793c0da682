#!/usr/bin/env python3
"""A scene of the `collapse` case's column (apps/verify/verify_plastic.cpp, run_collapse).

    collapse_scene.py A L0 [MU] > SCENE.toml

bench/scenes/collapse_a3.toml with the height a (column 1 m wide), the spacing L0, the
domain, walls and duration 4 sqrt(H/g) + 1 s that run_collapse sets for them, and with MU
given, `spin = true` and `rolling_friction = MU` in [contact] (without it the contacts act
through the centres). Run it with `embank run`, then read the run-out with collapse_toe.py.
"""
import math
import pathlib
import sys


def main():
    a, l0 = float(sys.argv[1]), float(sys.argv[2])
    mu = sys.argv[3] if len(sys.argv) > 3 else None
    src = (pathlib.Path(__file__).resolve().parents[1] / "scenes" / "collapse_a3.toml").read_text()
    h, reach = a, 2.0 + 3.0 * a
    dy = 4 * l0 * math.sqrt(3.0) / 2.0
    edits = [
        ("duration = 1.2\n", "duration = %.6g\n" % (4.0 * math.sqrt(h / 9.81) + 1.0)),
        ("l0 = 0.1\n", "l0 = %g\n" % l0),
        ("x_min = -0.4\n", "x_min = %g\n" % (-4 * l0)),  # both walls
        ("y_min = -0.3464101615", "y_min = %.10f" % -dy),
        ("y_max = 3.0\n", "y_max = %g\n" % h),
        ("y_max = 3.5\n", "y_max = %g\n" % (h + 0.5)),
        ("x_max = 13.0\n", "x_max = %g\n" % (reach + 2.0)),
        ("x_max = 12.0\n", "x_max = %g\n" % (reach + 1.0)),
        ("y_max = 4.0\n", "y_max = %g\n" % (h + 1.0)),
    ]
    if mu is not None:
        edits.append(("restitution = 0.2\n", "restitution = 0.2\nspin = true\nrolling_friction = %s\n" % mu))
    for old, new in edits:
        if old not in src:
            sys.exit("collapse_scene.py: %r not found in collapse_a3.toml" % old)
        src = src.replace(old, new)
    sys.stdout.write(src)


if __name__ == "__main__":
    main()
