"""Accuracy/speed table of the integrator settings a user may choose (issue 10, item 3).

For each setting (integrator, tolerance, tick or step): a walk from Geyer's initial state,
its speed on one core (simulated seconds per CPU second of this process; wall time counts
the machine's other load, CPU time less so), the accepted and rejected steps per simulated
second, and its deviation from the converged reference (RK4, 25 µs) on the figures of the
accuracy contract: speed and stride time (limit 2 %), stance fraction (0.01), the first five
gait events (5 ms). ``contract`` says whether a setting meets all four; ``fell`` whether it
walked the whole time. Prints a Markdown table (docs/model_notes.md, "Core speed").

    nice -n 12 .venv/bin/python benchmarks/integrator_table.py [--duration 30] [--rounds 2] [--only TEXT ...]

``--rounds``: each setting's walk is timed that many times, interleaved over the settings,
and the fastest CPU time is kept (the load of a shared machine only ever slows a walk down).
A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from bench_walk import REFERENCE, first_events_s
from geyer_sim.analysis.gait import summarise
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation

RK4 = {"integration.integrator": "rk4"}
# every setting spelled out (the defaults changed in issue 10): the model W, then the coupled one
HELD = {"integration.integrator": "ros2w", "integration.dt_s": 2.5e-4, "integration.jacobian": "stiff_forces"}
FOH = {"integration.integrator": "ros2w_foh", "integration.dt_s": 2.5e-4, "integration.jacobian": "stiff_forces"}
COUPLED = {"integration.jacobian": "coupled"}
SETTINGS = {
    "rk4, dt 25 us (reference)": REFERENCE,
    "rk4, dt 50 us": {**RK4, "integration.dt_s": 5e-5},
    "rk4, dt 100 us": {**RK4, "integration.dt_s": 1e-4},
    "ros2w, tick 0.25 ms, tol 5e-4": {**HELD, "integration.tolerance": 5e-4},
    "ros2w, tick 0.25 ms, tol 1e-3 (the old default)": HELD,
    "ros2w, tick 0.25 ms, tol 2e-3": {**HELD, "integration.tolerance": 2e-3},
    "ros2w, tick 0.25 ms, tol 5e-3": {**HELD, "integration.tolerance": 5e-3},
    "ros2w, tick 0.5 ms, tol 1e-3": {**HELD, "integration.dt_s": 5e-4},
    "ros2w, tick 1 ms, tol 1e-3": {**HELD, "integration.dt_s": 1e-3},
    "ros2w_foh, tick 0.25 ms, tol 1e-3": FOH,
    "ros2w_foh, tick 1 ms, tol 5e-4": {**FOH, "integration.dt_s": 1e-3, "integration.tolerance": 5e-4},
    "ros2w_foh, tick 1 ms, tol 1e-3": {**FOH, "integration.dt_s": 1e-3},
    "ros2w_foh, tick 1 ms, tol 2e-3": {**FOH, "integration.dt_s": 1e-3, "integration.tolerance": 2e-3},
    # W with the tendons' and contacts' coupling (integration.jacobian: coupled)
    "ros2w, tick 0.25 ms, tol 1e-3, W coupled": {**HELD, **COUPLED},
    "ros2w, tick 0.5 ms, tol 1e-3, W coupled": {**HELD, **COUPLED, "integration.dt_s": 5e-4},
    "ros2w_foh, tick 0.5 ms, tol 5e-4, W coupled": {**FOH, **COUPLED, "integration.dt_s": 5e-4, "integration.tolerance": 5e-4},
    "ros2w_foh, tick 0.5 ms, tol 1e-3, W coupled (default)": {},
    "ros2w_foh, tick 0.5 ms, tol 2e-3, W coupled": {**FOH, **COUPLED, "integration.dt_s": 5e-4, "integration.tolerance": 2e-3},
    "ros2w_foh, tick 1 ms, tol 5e-4, W coupled": {**FOH, **COUPLED, "integration.dt_s": 1e-3, "integration.tolerance": 5e-4},
    "ros2w_foh, tick 1 ms, tol 1e-3, W coupled": {**FOH, **COUPLED, "integration.dt_s": 1e-3},
}


def timed(sim: Simulation, duration_s: float):
    """One walk from the initial state: (result, CPU s, step counts of this walk)."""
    sim.reset()
    steps0 = sim.step_stats.copy()  # reset() does not clear the counters
    cpu0 = time.process_time()
    result = sim.run(duration_s)
    return result, time.process_time() - cpu0, sim.step_stats - steps0


def contract_deviation(result, summary: dict, ref_summary: dict, ref_events_s: np.ndarray):
    """The accuracy contract's figures of a walk against the reference: (speed %, stride %,
    stance fraction, first five events ms, whether all four are within 2 %, 2 %, 0.01, 5 ms)."""
    d_speed = (summary["mean_speed_mps"] / ref_summary["mean_speed_mps"] - 1) * 100
    d_stride = (summary["stride_time_s"] / ref_summary["stride_time_s"] - 1) * 100
    d_stance = max(abs(summary["stance_fraction"][k] - ref_summary["stance_fraction"][k]) for k in ("left", "right"))
    d_ev = np.abs(np.array(first_events_s(result)) - ref_events_s).max() * 1e3
    ok = abs(d_speed) <= 2 and abs(d_stride) <= 2 and d_stance <= 0.01 and d_ev <= 5
    return d_speed, d_stride, d_stance, d_ev, ok


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--only", nargs="+", default=None, metavar="TEXT",
                        help="only the settings whose name contains one of these (the reference always)")
    args = parser.parse_args()

    reference = next(iter(SETTINGS))
    chosen = {name: o for name, o in SETTINGS.items()
              if name == reference or args.only is None or any(t in name for t in args.only)}
    sims = {}
    for name, overrides in chosen.items():
        sims[name] = Simulation(load_parameters(overrides=overrides))
        sims[name].run(0.01)  # compile or load outside the timing
    best_cpu = dict.fromkeys(chosen, float("inf"))
    results = {}
    for _ in range(args.rounds):
        for name, sim in sims.items():
            result, cpu, steps = timed(sim, args.duration)
            best_cpu[name] = min(best_cpu[name], cpu)
            results[name] = (result, summarise(result), steps)
    ref, s_ref, _ = results[reference]
    ev_ref = np.array(first_events_s(ref))

    print(f"| setting | x real time (CPU) | CPU s per sim s | steps/s (rejected err, event) | speed % | "
          f"stride % | stance | events ms | contract |  ({args.duration:g} s walks, best of {args.rounds})")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in chosen:
        result, s, steps = results[name]
        cpu = best_cpu[name]
        if s["fell"] or not result.events.heel_strike_s[1][1:]:
            print(f"| {name} | {args.duration / cpu:.1f} | {cpu / args.duration:.3f} | | fell at "
                  f"{result.fall_time_s:.1f} s | | | | no |")
            continue
        d_speed, d_stride, d_stance, d_ev, ok = contract_deviation(result, s, s_ref, ev_ref)
        step_text = "" if not steps[0] else (
            f"{steps[0] / args.duration:.0f} ({steps[1] / args.duration:.0f}, {steps[2] / args.duration:.0f})")
        print(f"| {name} | {args.duration / cpu:.1f} | {cpu / args.duration:.3f} | {step_text} | {d_speed:+.2f} | "
              f"{d_stride:+.2f} | {d_stance:.4f} | {d_ev:.1f} | {'yes' if ok else 'no'} |")


if __name__ == "__main__":
    main()
