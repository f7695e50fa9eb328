"""60 s walks of every shipped device with each built-in controller (docs/devices.md).

    .venv/bin/python benchmarks/device_walks.py [--duration 60] [--json out/device_walks.json]

Per run: fall, speed, stride, net metabolic cost of transport (J/(kg·m), per kg of the
person, 80 kg), and per actuated joint (from 10 s on) the tracking error (delivered −
commanded, RMS), delivered net work, actuator work and interface loss per stride. Rows:
no device (ideal) with each controller and unassisted; each device unpowered (mass only,
a perfectly transparent actuator), with its actuators but no command (transparency), and
with each controller.
"""

from __future__ import annotations

import argparse
import json
import time

from assist_controllers.lib import as_assist_hook, get_controller_class
from geyer_sim.analysis.gait import device_summary, summarise
from geyer_sim.model.device import SHIPPED, load_device
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation

CONTROLLERS = ("afo", "time_profile")
WINDOW_S = 10.0


def walk(device, controller: str | None, duration_s: float) -> dict:
    sim = Simulation(load_parameters(), device=device)
    hook = None if controller is None else as_assist_hook(get_controller_class(controller)({}))
    t0 = time.perf_counter()
    result = sim.run(duration_s, assist=hook, control_period_s=1e-3)
    s = summarise(result)
    row = {
        "device": "ideal" if device is None else device.name, "controller": controller or "none",
        "fell": result.fell, "fall_time_s": result.fall_time_s if result.fell else None,
        "fall_cause": result.fall_cause, "speed_mps": s["mean_speed_mps"], "stride_s": s["stride_time_s"],
        "cot_j_per_kg_m": s["metabolic_cost_of_transport_j_per_kg_m"], "wall_s": round(time.perf_counter() - t0, 1),
    }
    if device is not None:
        row["device_summary"] = device_summary(result, device, start_after_s=WINDOW_S)
        row["packets_lost"] = sim.device_io.packets_lost
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = [walk(None, c, args.duration) for c in (None, *CONTROLLERS)]
    for name in SHIPPED:
        device = load_device(name)
        rows.append(walk(device.without_actuators(), None, args.duration))
        rows.append(walk(device, None, args.duration))
        rows += [walk(device, c, args.duration) for c in CONTROLLERS]
    for r in rows:
        joints = r.get("device_summary", {}).get("joints", {})
        extra = "; ".join(
            f"{j}: err {m['tracking_error_rms_nm']:.2f} N·m, deliv {m['delivered_net_work_j']:.0f} J, "
            f"act {m['actuator_net_work_j']:.0f} J, loss {m['interface_loss_per_stride_j'] or 0:.2f} J/stride"
            for j, m in joints.items() if j.startswith("left"))
        print(f"{r['device']:<28} {r['controller']:<13} fell {r['fell']!s:<5} "
              f"{r['fall_time_s'] or '':<8} speed {r['speed_mps']} stride {r['stride_s']} CoT {r['cot_j_per_kg_m']} "
              f"| {extra}", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1, default=float)


if __name__ == "__main__":
    main()
