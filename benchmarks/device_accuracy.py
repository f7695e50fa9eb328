"""Accuracy of the default integrator with a device, against the converged reference.

For each shipped device, unpowered (actuators worn, zero command) and with a controller
(the hip exo with the AFO, the ankle devices with the time profile), a walk with the default
integrator (adaptive ROS2 W-method: tolerance 1e-3 and 250 µs tick, with an actuated ankle
50 µs and 3e-5) and with the converged
reference (RK4, 25 µs), and the figures of the accuracy contract (issue #10,
``bench_walk.py``): speed and stride time within 2 %, stance fraction within 0.01, the first
five gait events within 5 ms, over 30 s. Also printed: the steady stride (median of the last
10 s), the number of short "strides" (< 0.6 s: a heel bounce or a swing foot scuffing the
ground, see docs/devices.md), the first gait event (of the first 20) that differs by more
than 5 ms, the neural tick and tolerance ros2w used (with an actuated ankle the finer
``integration.actuated_ankle_*``, ``device.integration_with_device``) and the CPU times.

    .venv/bin/python benchmarks/device_accuracy.py [--duration 30] [--tolerance 1e-3 ...]
        [--cases ankle_emulator:none ...] [--set KEY=VALUE ...] [--json out/device_accuracy.json]

``--set`` applies to the walks compared with the reference (``--set integration.integrator=rk4
--set integration.dt_s=1.25e-5``: is the reference itself converged?), e.g. ``--set integration.actuated_ankle_dt_s=2.5e-4
--set integration.actuated_ankle_tolerance=1e-3`` for ros2w's plain settings with an ankle
device (the table before the actuated-ankle integration, docs/devices.md).

A benchmark, not a test (``tests/test_device.py::test_default_integrator_tracks_rk4_with_a_device``
is the short check).
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

import numpy as np
from assist_controllers.lib import as_assist_hook, get_controller_class
from geyer_sim.analysis.gait import summarise
from geyer_sim.model.device import SHIPPED, load_device
from geyer_sim.model.parameters import load_parameters, parse_value
from geyer_sim.model.simulation import Simulation

REFERENCE = {"integration.integrator": "rk4", "integration.dt_s": 2.5e-5}
CONTROLLER_OF = {"hip_exo": "afo", "ankle_exo": "time_profile", "ankle_emulator": "time_profile"}
SHORT_STRIDE_S = 0.6
STEADY_LAST_S = 10.0


def walk(device_name: str, controller: str | None, overrides: dict, duration_s: float) -> dict:
    device = None if device_name == "none" else load_device(device_name)
    sim = Simulation(load_parameters(overrides=overrides), device=device)
    hook = None if controller is None else as_assist_hook(get_controller_class(controller)({}))
    cpu0 = time.process_time()
    result = sim.run(duration_s, assist=hook, control_period_s=1e-3)
    cpu = time.process_time() - cpu0
    s = summarise(result)
    used = sim.params  # with an actuated ankle, ros2w's finer integration (integration_with_device)
    hs, to = result.events.heel_strike_s, result.events.toe_off_s
    left = np.asarray(hs[0])
    strides = np.diff(left)
    late = strides[left[1:] > duration_s - STEADY_LAST_S]
    events = sorted([(t, "HS L") for t in hs[0]] + [(t, "HS R") for t in hs[1]]
                    + [(t, "TO L") for t in to[0]] + [(t, "TO R") for t in to[1]])
    return {
        "fell": result.fell, "speed_mps": s["mean_speed_mps"], "stride_s": s["stride_time_s"],
        "stance": s["stance_fraction"], "first_five_s": [hs[1][0], to[0][0], hs[0][0], to[1][0], hs[1][1]],
        "events": events[:20], "steady_stride_s": float(np.median(late)) if len(late) else float("nan"),
        "short_strides": int(np.sum(strides < SHORT_STRIDE_S)), "cpu_s": cpu,
        "integrator": used.integrator, "dt_s": used.dt_s, "tolerance": used["integration.tolerance"],
    }


def compare(ours: dict, ref: dict) -> dict:
    d_events = np.abs(np.array(ours["first_five_s"]) - np.array(ref["first_five_s"])) * 1e3
    first_off = None
    for (t_a, k_a), (t_b, k_b) in zip(ours["events"], ref["events"]):
        if k_a != k_b or abs(t_a - t_b) > 5e-3:
            first_off = f"{k_b} at {t_b:.3f} s (ours: {k_a} at {t_a:.3f} s)"
            break
    out = {
        "speed_pct": (ours["speed_mps"] / ref["speed_mps"] - 1) * 100,
        "stride_pct": (ours["stride_s"] / ref["stride_s"] - 1) * 100,
        "stance": max(abs(ours["stance"][k] - ref["stance"][k]) for k in ("left", "right")),
        "first_five_ms": float(d_events.max()),
        "steady_stride_pct": (ours["steady_stride_s"] / ref["steady_stride_s"] - 1) * 100,
        "first_event_off": first_off,
    }
    out["meets_contract"] = bool(abs(out["speed_pct"]) <= 2 and abs(out["stride_pct"]) <= 2
                                 and out["stance"] <= 0.01 and out["first_five_ms"] <= 5)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--tolerance", type=float, nargs="+", default=[1e-3],
                        help="ros2w tolerances to compare (default: the default 1e-3)")
    parser.add_argument("--cases", nargs="+", default=None,
                        help="DEVICE:CONTROLLER (controller 'none' = unpowered, device 'none' = the ideal "
                             "device, for comparison); default: every shipped device, unpowered and with a controller")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="parameter override for the ros2w walks")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    extra = {k: parse_value(v) for k, _, v in (t.partition("=") for t in args.set)}
    cases = ([tuple(c.split(":")) for c in args.cases] if args.cases else
             [(d, c) for d in SHIPPED for c in ("none", CONTROLLER_OF[d])])
    rows = []
    for device_name, controller in cases:
        ctrl = None if controller == "none" else controller
        ref = walk(device_name, ctrl, REFERENCE, args.duration)
        print(f"{device_name:<15} {controller:<13} rk4 25 us   : speed {ref['speed_mps']:.4f} m/s stride "
              f"{ref['stride_s']:.4f} s (steady {ref['steady_stride_s']:.3f}) stance {ref['stance']['left']:.4f} "
              f"short strides {ref['short_strides']} fell {ref['fell']} [{ref['cpu_s']:.0f} s CPU]", flush=True)
        for tol in args.tolerance:
            ours = walk(device_name, ctrl, {"integration.tolerance": tol, **extra}, args.duration)
            c = compare(ours, ref)
            label = f"{ours['integrator']} {ours['dt_s'] * 1e6:g} us" + (f" {ours['tolerance']:g}" if ours["integrator"] == "ros2w" else "")
            print(f"{'':<29} {label:<19}: speed {c['speed_pct']:+.2f} % stride {c['stride_pct']:+.2f} % "
                  f"(steady {c['steady_stride_pct']:+.2f} %) stance {c['stance']:.4f} first five "
                  f"{c['first_five_ms']:.1f} ms short strides {ours['short_strides']} fell {ours['fell']} -> "
                  f"{'meets' if c['meets_contract'] else 'FAILS'} the contract; first event off by > 5 ms: "
                  f"{c['first_event_off']} [{ours['cpu_s']:.1f} s CPU, {ours['cpu_s'] / ref['cpu_s'] * 100:.0f} % of rk4's]",
                  flush=True)
            rows.append({"device": device_name, "controller": controller, "tolerance": tol,
                         "reference": ref, "ros2w": ours, "comparison": c})
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1, default=float)


if __name__ == "__main__":
    main()
