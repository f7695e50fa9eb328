"""Benchmark of the walking core: speed of the default integrator and its accuracy.

Prints, for the default integrator (adaptive ROS2 W-method) and the converged reference
(RK4, 25 µs): the real-time factor of 30 s of walking on one core (simulated seconds per CPU
second of this process, so other load on the machine does not count), cold-start (first JIT,
empty numba cache; ``NUMBA_CACHE_DIR`` at a new temporary folder) and warm-start times of a
fresh process (wall time, so machine load counts), and the steady speed, stride
period, stance fraction and first-event errors against the reference.

    .venv/bin/python benchmarks/bench_walk.py [--duration 30] [--skip-reference]
    .venv/bin/python benchmarks/bench_walk.py --baseline /tmp/old [--rounds 5]

``--baseline SRC``: the default integrator of this tree against that of another source tree
(e.g. ``git archive main | tar -x -C /tmp/old``; its numba cache in ``SRC/.numba_cache``),
each walk in a fresh process, interleaved (new, old, new, old, ...) so that the load of a
shared machine hits both alike; prints the median CPU real-time factor of each, their ratio
and whether the two give the same rows bit for bit. ``--baseline-numba-opt N`` runs the
baseline with ``NUMBA_OPT=N`` (LLVM optimisation level, numba's default 3; its cache then in
``SRC/.numba_cache_optN``): with a copy of this tree as SRC, the run speed of another level.

Targets: ≥ 60× real time on the converged gait (issue 10; issue 2 asked for 20×, 3× of
today's is what ``--baseline`` checks); speed and stride within 2 %,
stance within 0.01, first five events within 5 ms of the reference. Issue 10: cold start
≤ 20 s, warm start ≤ 1.5 s, with the core a user gets (the ahead-of-time compiled one where
``make setup`` built it, ``model/aot.py``), and for comparison with numba's JIT alone.
``--startup-only`` measures the start-up alone. A benchmark, not a test.

``--candidate KEY=VALUE ...``: a candidate default (parameter overrides, e.g.
``integration.jacobian=coupled integration.dt_s=5e-4``) against today's default in this tree,
each walk in a fresh process, interleaved; prints the ratio and the candidate's accuracy
against the reference.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from geyer_sim.analysis.gait import summarise
from geyer_sim.model.parameters import REFERENCE_INTEGRATION as REFERENCE
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation

TARGET_RTF = 60.0  # issue 10 item 2 (issue 2 asked for 20)
TARGET_SPEEDUP = 3.0  # issue 10 item 2: new default against the old, --baseline
TARGET_COLD_START_S = 20.0  # issue 10 item 4: empty numba cache
TARGET_WARM_START_S = 1.5
STARTUP_SNIPPET = (
    "import time; t=time.perf_counter();"
    "from geyer_sim.model.simulation import Simulation;"
    "from geyer_sim.model.parameters import load_parameters;"
    "Simulation(load_parameters()).run(0.01);"
    "print(time.perf_counter()-t)"
)


WALK_SNIPPET = """
import hashlib, json, sys, time
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation
sim = Simulation(load_parameters(overrides=json.loads(sys.argv[1])))
sim.run(0.01); sim.reset()
c0 = time.process_time(); r = sim.run(float(sys.argv[2])); cpu = time.process_time() - c0
print(json.dumps({"cpu_s": cpu, "rows_sha": hashlib.sha256(r.rows.tobytes()).hexdigest(),
                  "steps": [int(v) for v in sim.step_stats]}))
"""


def walk_in_process(src: str | None, overrides: dict, duration_s: float, numba_opt: str | None = None) -> dict:
    """One timed walk in a fresh process, from this tree (src None) or another source tree."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = os.path.join(src, "src", "geyer_sim")
        env["NUMBA_CACHE_DIR"] = os.path.join(src, ".numba_cache" + (f"_opt{numba_opt}" if numba_opt else ""))
        if numba_opt:
            env["NUMBA_OPT"] = numba_opt
    out = subprocess.run([sys.executable, "-c", WALK_SNIPPET, json.dumps(overrides), str(duration_s)],
                         env=env, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def compare_candidate(candidate: dict, duration_s: float, rounds: int) -> None:
    """The candidate setting against the default, both in this tree, interleaved fresh processes."""
    walk_in_process(None, candidate, 0.01)
    new, old = [], []
    for _ in range(rounds):
        new.append(walk_in_process(None, candidate, duration_s))
        old.append(walk_in_process(None, {}, duration_s))
    rtf_new = sorted(duration_s / w["cpu_s"] for w in new)[rounds // 2]
    rtf_old = sorted(duration_s / w["cpu_s"] for w in old)[rounds // 2]
    print(f"candidate {candidate} {duration_s:g} s walk, median of {rounds} interleaved fresh processes: "
          f"{rtf_new:.1f}x real time (CPU), default {rtf_old:.1f}x -> ratio {rtf_new / rtf_old:.2f} "
          f"(target {TARGET_SPEEDUP:g}); steps {new[0]['steps']}, default {old[0]['steps']}")
    ours, ref = (Simulation(load_parameters(overrides=o)).run(duration_s) for o in (candidate, REFERENCE))
    s_ours, s_ref = summarise(ours), summarise(ref)
    d_speed = (s_ours["mean_speed_mps"] / s_ref["mean_speed_mps"] - 1) * 100
    d_stride = (s_ours["stride_time_s"] / s_ref["stride_time_s"] - 1) * 100
    d_stance = max(abs(s_ours["stance_fraction"][k] - s_ref["stance_fraction"][k]) for k in ("left", "right"))
    d_events_ms = np.abs(np.array(first_events_s(ours)) - np.array(first_events_s(ref))).max() * 1e3
    print(f"candidate vs reference: fell={s_ours['fell']} speed {d_speed:+.2f} % (limit 2), stride {d_stride:+.2f} % "
          f"(limit 2), stance {d_stance:.4f} (limit 0.01), first five events max {d_events_ms:.1f} ms (limit 5)")


def compare_with_baseline(src: str, duration_s: float, rounds: int, overrides: dict,
                          numba_opt: str | None = None) -> None:
    walk_in_process(src, overrides, 0.01, numba_opt)  # compile the baseline into its cache first
    walk_in_process(None, overrides, 0.01)  # and this tree
    new, old = [], []
    for _ in range(rounds):
        new.append(walk_in_process(None, overrides, duration_s))
        old.append(walk_in_process(src, overrides, duration_s, numba_opt))
    rtf_new = sorted(duration_s / w["cpu_s"] for w in new)[rounds // 2]
    rtf_old = sorted(duration_s / w["cpu_s"] for w in old)[rounds // 2]
    same = {w["rows_sha"] for w in new} == {w["rows_sha"] for w in old} and len({w["rows_sha"] for w in new}) == 1
    print(f"{overrides or 'default'} {duration_s:g} s walk, median of {rounds} interleaved fresh processes: "
          f"this tree {rtf_new:.1f}x real time (CPU), baseline {rtf_old:.1f}x -> ratio {rtf_new / rtf_old:.2f} "
          f"(target {TARGET_SPEEDUP:g}); "
          f"rows bit for bit the same: {same}; steps this tree {new[0]['steps']}, baseline {old[0]['steps']}")


def startup_time_s(cache_dir: str, core: str = "auto") -> float:
    """Wall time of a fresh process to its first steps; ``core``: GEYER_SIM_CORE (model/aot.py)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, GEYER_SIM_CORE=core)
    out = subprocess.run(
        [sys.executable, "-c", STARTUP_SNIPPET], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def timed_walk(overrides: dict, duration_s: float):
    sim = Simulation(load_parameters(overrides=overrides))
    sim.run(0.01)  # compile outside the timing
    sim.reset()
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = sim.run(duration_s)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    return result, duration_s / cpu, duration_s / wall


def first_events_s(result) -> list[float]:
    hs, to = result.events.heel_strike_s, result.events.toe_off_s
    return [hs[1][0], to[0][0], hs[0][0], to[1][0], hs[1][1]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--skip-reference", action="store_true")
    parser.add_argument("--startup-only", action="store_true")
    parser.add_argument("--baseline", metavar="SRC", help="source tree to compare the default with")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--baseline-numba-opt", choices=("0", "1", "2", "3"), help="NUMBA_OPT of the baseline")
    parser.add_argument("--candidate", nargs="+", metavar="KEY=VALUE", help="a candidate default's overrides")
    args = parser.parse_args()
    if args.candidate:
        from geyer_sim.model.parameters import parse_value

        candidate = {k: parse_value(v) for k, v in (a.split("=", 1) for a in args.candidate)}
        compare_candidate(candidate, args.duration, args.rounds)
        return
    if args.baseline:
        compare_with_baseline(args.baseline, args.duration, args.rounds, {}, args.baseline_numba_opt)
        return

    from geyer_sim.model import aot

    core = "ahead-of-time compiled core" if aot.available() else f"JIT core ({aot.status()})"
    with tempfile.TemporaryDirectory() as cache:
        cold = startup_time_s(cache)
        warm = startup_time_s(cache)
    with tempfile.TemporaryDirectory() as cache:
        cold_jit = startup_time_s(cache, "jit")
        warm_jit = startup_time_s(cache, "jit")
    print(f"start-up of a fresh process (import + 10 ms walk), JIT core alone (GEYER_SIM_CORE=jit): cold (empty "
          f"numba cache) {cold_jit:.1f} s, warm {warm_jit:.2f} s")
    print(
        f"start-up of a fresh process with the {core}: cold (empty numba cache) {cold:.1f} s, "
        f"target {TARGET_COLD_START_S:.0f} s -> ratio {cold / TARGET_COLD_START_S:.2f}; warm {warm:.2f} s, "
        f"target {TARGET_WARM_START_S:g} s -> ratio {warm / TARGET_WARM_START_S:.2f} (ratio <= 1 meets it)"
    )

    if args.startup_only:
        return
    runs = {"default (ros2w)": {}}
    if not args.skip_reference:
        runs["reference (rk4 25 us)"] = REFERENCE
    results = {}
    for name, overrides in runs.items():
        result, rtf_cpu, rtf_wall = timed_walk(overrides, args.duration)
        results[name] = (result, summarise(result))
        s = results[name][1]
        print(
            f"{name:24s} {args.duration:.0f} s walk: {rtf_cpu:6.1f}x real time (CPU), "
            f"{rtf_wall:6.1f}x (wall); target {TARGET_RTF:.0f}x -> ratio {rtf_cpu / TARGET_RTF:.2f}; "
            f"fell={s['fell']} speed {s['mean_speed_mps']:.4f} m/s stride {s['stride_time_s']:.4f} s "
            f"stance {s['stance_fraction']['left']:.4f}"
        )
    if args.skip_reference:
        return
    (ours, s_ours), (ref, s_ref) = results["default (ros2w)"], results["reference (rk4 25 us)"]
    d_speed = (s_ours["mean_speed_mps"] / s_ref["mean_speed_mps"] - 1) * 100
    d_stride = (s_ours["stride_time_s"] / s_ref["stride_time_s"] - 1) * 100
    d_stance = max(abs(s_ours["stance_fraction"][k] - s_ref["stance_fraction"][k]) for k in ("left", "right"))
    d_events_ms = np.abs(np.array(first_events_s(ours)) - np.array(first_events_s(ref))) * 1e3
    print(
        f"default vs reference: speed {d_speed:+.2f} % (limit 2), stride {d_stride:+.2f} % (limit 2), "
        f"stance {d_stance:.4f} (limit 0.01), first five events max {d_events_ms.max():.1f} ms (limit 5)"
    )


if __name__ == "__main__":
    main()
