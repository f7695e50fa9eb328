"""Largest step down, step up and slope the walker crosses without falling (no retuning).

For each kind, bisection on the magnitude between a value it survives and one it falls on.
The terrain change starts at x = 3 m (reached after ≈ 2.4 s); a trial walks 15 s, so it
covers ≈ 10 strides after the change.

    .venv/bin/python benchmarks/terrain_tolerance.py [--duration 15] [--iterations 6] [--set KEY=VALUE ...]

``--set``: parameter overrides for every trial (e.g. a candidate integrator setting).
"""

from __future__ import annotations

import argparse

from geyer_sim.model.parameters import load_parameters, parse_value
from geyer_sim.model.simulation import Simulation

KINDS = {
    # name: (overrides for a magnitude, first magnitude that should pass, one that should fail)
    "step down (m)": (lambda v: {"terrain.kind": "step", "terrain.step_height_m": -v}, 0.0, 0.3),
    "step up (m)": (lambda v: {"terrain.kind": "step", "terrain.step_height_m": v}, 0.0, 0.2),
    "uphill slope (deg)": (lambda v: {"terrain.kind": "slope", "terrain.slope_deg": v}, 0.0, 20.0),
    "downhill slope (deg)": (lambda v: {"terrain.kind": "slope", "terrain.slope_deg": -v}, 0.0, 20.0),
}


def walks(overrides: dict, duration_s: float, extra: dict | None = None) -> tuple[bool, str]:
    params = load_parameters(overrides={"terrain.start_x_m": 3.0, **(extra or {}), **overrides})
    result = Simulation(params).run(duration_s)
    return (not result.fell), (f"{result.fall_cause} at {result.fall_time_s:.2f} s" if result.fell else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=15.0)
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE", help="overrides for every trial")
    args = parser.parse_args()
    extra = {k: parse_value(v) for k, v in (a.split("=", 1) for a in args.set)}
    for name, (overrides, good, bad) in KINDS.items():
        ok, _ = walks(overrides(bad), args.duration, extra)
        if ok:
            print(f"{name}: walks even at {bad:g} (upper end of the search)")
            continue
        last_fail = ""
        for _ in range(args.iterations):
            mid = 0.5 * (good + bad)
            ok, why = walks(overrides(mid), args.duration, extra)
            if ok:
                good = mid
            else:
                bad, last_fail = mid, why
        print(f"{name}: walks at {good:.4g}, falls at {bad:.4g} ({last_fail})")


if __name__ == "__main__":
    main()
