"""Batch throughput of the core: N walks on all cores against N/cores × one walk (issue 10, item 5).

A CMA-ES generation is N independent walks (λ = 16 walks of 10 s in SCONE's workload). This
runs them on a ``concurrent.futures.ProcessPoolExecutor`` of one process per core (each
process warmed up first: imports and the numba cache load are not part of a generation), and
compares the wall time of the whole batch with N/cores × the wall time of one walk, the
same walk run alone in a warmed process just before. Target: ratio ≤ 1.05.

Also printed: the CPU time of each walk in the batch against the one alone (a walk that
runs slower beside another on the same machine: shared caches, memory bandwidth, SMT
siblings), and the load average, because on a machine shared with other work the wall ratio
measures the other work as well.

    nice -n 12 .venv/bin/python benchmarks/bench_batch.py [--walks 16] [--duration 10] [--workers N]
        [--set integration.integrator=ros2w_foh --set integration.dt_s=1e-3]

The walks differ as a population does: each scales the initial forward speed by a small
factor (±2 %), so no two are the same computation. A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import time

TARGET_RATIO = 1.05
_SIM = {}


def _parse_overrides(items: list[str]) -> dict:
    overrides = {}
    for item in items:
        key, value = item.split("=", 1)
        try:
            overrides[key] = float(value)
        except ValueError:
            overrides[key] = value
    return overrides


def _warm(overrides: dict) -> None:
    """Process initializer: import, load the cached kernels, one 10 ms walk."""
    from geyer_sim.model.parameters import load_parameters
    from geyer_sim.model.simulation import Simulation

    Simulation(load_parameters(overrides=overrides), keep_history=False).run(0.01)
    _SIM["overrides"] = overrides


def walk(index: int, n_walks: int, duration_s: float) -> tuple[float, float, float, float, float]:
    """One population member's walk; returns (wall s, CPU s, distance m, set-up wall s, set-up CPU s)."""
    from geyer_sim.model.parameters import load_parameters
    from geyer_sim.model.simulation import Simulation

    t0, s0 = time.perf_counter(), time.process_time()
    overrides = dict(_SIM["overrides"])
    base = load_parameters(overrides=overrides)["initial_state.forward_velocity_m_s"]
    overrides["initial_state.forward_velocity_m_s"] = base * (0.98 + 0.04 * index / max(1, n_walks - 1))
    sim = Simulation(load_parameters(overrides=overrides), keep_history=False)
    c0, w0 = time.process_time(), time.perf_counter()
    sim.run(duration_s)
    return time.perf_counter() - w0, time.process_time() - c0, float(sim.y[0]), w0 - t0, c0 - s0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--walks", type=int, default=16)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--workers", type=int, default=os.cpu_count())
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    overrides = _parse_overrides(args.set)
    n, cores = args.walks, args.workers

    with cf.ProcessPoolExecutor(max_workers=1, initializer=_warm, initargs=(overrides,)) as pool:
        pool.submit(time.sleep, 0).result()
        singles = [pool.submit(walk, i, n, args.duration).result() for i in (0, n // 2, n - 1)]
    one_wall = min(s[0] for s in singles)
    one_cpu = min(s[1] for s in singles)

    with cf.ProcessPoolExecutor(max_workers=cores, initializer=_warm, initargs=(overrides,)) as pool:
        for f in [pool.submit(time.sleep, 0.5) for _ in range(cores)]:  # start and warm every worker
            f.result()
        load0 = os.getloadavg()[0]
        w0 = time.perf_counter()
        batch = list(pool.map(walk, range(n), [n] * n, [args.duration] * n))
        batch_wall = time.perf_counter() - w0
        load1 = os.getloadavg()[0]

    ideal = n / cores * one_wall
    mean_cpu = sum(b[1] for b in batch) / n
    mean_wall = sum(b[0] for b in batch) / n
    mean_setup = sum(b[3] for b in batch) / n
    mean_setup_cpu = sum(b[4] for b in batch) / n
    print(f"one walk of {args.duration:g} s alone: {one_wall:.2f} s wall, {one_cpu:.2f} s CPU "
          f"({args.duration / one_cpu:.1f}x real time per CPU s); {overrides or 'default settings'}")
    print(f"{n} walks on {cores} processes: {batch_wall:.2f} s wall; ideal N/cores x one walk = "
          f"{ideal:.2f} s -> ratio {batch_wall / ideal:.3f} (target <= {TARGET_RATIO})")
    print(f"per walk in the batch: {mean_wall:.2f} s wall walking + {mean_setup:.2f} s wall "
          f"({mean_setup_cpu:.3f} s CPU) set-up (parameters, Simulation), vs alone {one_wall:.2f} s wall walking")
    print(f"CPU per walk in the batch {mean_cpu:.2f} s vs alone {one_cpu:.2f} s -> ratio "
          f"{mean_cpu / one_cpu:.3f}; load average {load0:.1f} -> {load1:.1f} on {os.cpu_count()} CPUs "
          f"(other work on the machine inflates the wall ratio)")


if __name__ == "__main__":
    main()
