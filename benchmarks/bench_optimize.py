"""Optimisation throughput: the SCONE-style workload on 1 worker, all local cores and a scheduler.

One CMA-ES generation of λ = 16 walks of 10 s around Geyer's gains (the first generation of
``studies/speed_1.35.yaml``: 13 reflex parameters, σ₀ = 3 % of each range), evaluated

1. by a Dask LocalCluster with 1 worker,
2. by a LocalCluster with one worker per core,
3. through a ``dask scheduler`` and ``dask worker`` processes started here (127.0.0.1),

each ``--repeat`` times (default 3, interleaved; the median is printed with the range), for
each ``--worker-saturation`` given for the LocalClusters (walks the scheduler queues per
worker thread; default the optimiser's, ``geyer_sim.optimize.evaluators.WORKER_SATURATION``)
and ``--scheduler-saturation`` for the scheduler process (default the README recipe's 1.0).
Printed per configuration: evaluations per second; parallel efficiency = evaluations/s /
(workers × evaluations/s of 1 worker) (target ≥ 0.85 on 2 cores); the engine's overhead
per evaluation = (generation wall × workers − Σ the evaluations' own wall time) / λ, i.e.
what dispatching, serialising and waiting cost beyond the walks (target ≤ 5 ms; on
several workers it includes the idle tail of a generation whose walks differ in length);
the time inside an evaluation that is not the compiled simulation (parameters, model
constants, objective terms); and the projected wall time of the 1000-generation workload.

    .venv/bin/python benchmarks/bench_optimize.py [--repeat 3] [--workers N] [--worker-saturation S ...]
        [--scheduler-saturation S]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from geyer_sim.optimize import load_spec
from geyer_sim.optimize.evaluators import (
    WORKER_SATURATION,
    connect_scheduler,
    local_cores,
    start_local_cluster,
)

REPO = Path(__file__).resolve().parents[1]
SPEC_PATH = REPO / "studies" / "speed_1.35.yaml"
GENERATIONS_PROJECTED = 1000
# The README's cluster recipe: one walk per worker at a time on a scheduler of its own (on a
# cluster the generation's tail over many workers matters more than a round trip per walk;
# on 2 shared cores it measured 0.89 against 0.80 with 2.0).
RECIPE_WORKER_SATURATION = 1.0


def first_generation(spec) -> list[dict[str, float]]:
    import cma
    from geyer_sim.optimize.run import _cma_options

    es = cma.CMAEvolutionStrategy(spec.start_unit(), spec.cma.sigma0, _cma_options(spec))
    return [spec.values_of(np.asarray(x)) for x in es.ask()]


def measure(evaluator, spec, candidates) -> dict[str, float]:
    evaluator.warm_up()
    t0 = time.perf_counter()
    outcomes = evaluator.evaluate(spec, candidates)
    wall = time.perf_counter() - t0
    workers = evaluator.workers
    eval_wall = sum(o["wall_s"] for o in outcomes)
    sim_wall = sum(o["sim_wall_s"] for o in outcomes)
    return {
        "wall_s": wall,
        "workers": workers,
        "evaluations_per_s": len(outcomes) / wall,
        "overhead_ms": 1e3 * (wall * workers - eval_wall) / len(outcomes),
        "in_evaluation_ms": 1e3 * (eval_wall - sim_wall) / len(outcomes),
        "falls": sum(o["fell"] for o in outcomes),
    }


class LocalSchedulerProcesses:
    """``dask scheduler`` + ``dask worker`` processes on 127.0.0.1 (stopped on exit).

    The scheduler picks a free port itself and names it in a scheduler file, which the
    workers and the client read (a port chosen here and handed over could be taken by
    another process in between: one run in five failed with "connection refused" that way).
    Their output goes to ``log_dir``, printed if the scheduler does not come up."""

    def __init__(self, workers: int, worker_saturation: float, log_dir: Path) -> None:
        dask = str(Path(sys.executable).with_name("dask"))
        self.scheduler_file = log_dir / "scheduler.json"
        self.logs = [log_dir / "scheduler.log"] + [log_dir / f"worker{i}.log" for i in range(workers)]
        # the setting of the LocalCluster of geyer_sim.optimize.evaluators, as the README's recipe
        env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION": str(worker_saturation)}
        file_arg = ["--scheduler-file", str(self.scheduler_file)]
        # --preload: the scheduler unpickles every task, so the first one would otherwise
        # import the model (numba, scipy: 2-4 s) while both workers wait (README, cluster recipe)
        commands = [[dask, "scheduler", "--host", "127.0.0.1", "--port", "0", *file_arg,
                     "--dashboard-address", "127.0.0.1:0", "--preload", "geyer_sim.optimize.evaluate"]]
        commands += [[dask, "worker", *file_arg, "--nthreads", "1", "--host", "127.0.0.1",
                      "--dashboard-address", "127.0.0.1:0", "--no-nanny"]] * workers
        self.procs = []
        for command, log in zip(commands, self.logs):
            with open(log, "wb") as out:
                self.procs.append(subprocess.Popen(command, env=env, stdout=out, stderr=subprocess.STDOUT))

    def address(self, timeout_s: float = 60.0) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.procs[0].poll() is not None:
                break
            try:
                return json.loads(self.scheduler_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        raise RuntimeError(f"dask scheduler did not start:\n{self.logs[0].read_text()[-2000:]}")

    def close(self) -> None:
        for p in reversed(self.procs):
            p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


def measure_scheduler(n: int, saturation: float, spec, candidates) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="bench_optimize_") as log_dir:
        return _measure_scheduler(n, saturation, spec, candidates, Path(log_dir))


def _measure_scheduler(n: int, saturation: float, spec, candidates, log_dir: Path) -> dict[str, float]:
    cluster = LocalSchedulerProcesses(n, saturation, log_dir)
    try:
        evaluator = connect_scheduler(cluster.address())
        try:
            # connect_scheduler returns once one worker is there; measure with all of them
            evaluator.client.wait_for_workers(n, timeout=120)
            return measure(evaluator, spec, candidates)
        finally:
            evaluator.close()
    finally:
        cluster.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per configuration (default 3)")
    parser.add_argument("--workers", type=int, default=local_cores(), help="local cores to use")
    parser.add_argument("--worker-saturation", type=float, nargs="+", default=[WORKER_SATURATION],
                        metavar="S", help="Dask worker saturation(s) to compare, interleaved "
                        f"(default {WORKER_SATURATION:g}, the optimiser's LocalCluster)")
    parser.add_argument("--scheduler-saturation", type=float, default=RECIPE_WORKER_SATURATION,
                        metavar="S", help="worker saturation of the dask scheduler process "
                        f"(default {RECIPE_WORKER_SATURATION:g}, the README's cluster recipe)")
    args = parser.parse_args()
    spec = load_spec(SPEC_PATH)
    candidates = first_generation(spec)
    n = args.workers
    print(f"workload: one generation of λ = {len(candidates)} walks of {spec.walk.duration_s:g} s "
          f"({SPEC_PATH.relative_to(REPO)}), {args.repeat} interleaved repeats; {n} local cores; "
          f"worker saturation {', '.join(f'{s:g}' for s in args.worker_saturation)}")
    kinds = ("1 worker", f"LocalCluster, {n} workers", f"dask scheduler + {n} dask worker")
    results: dict[tuple[float, str], list[dict[str, float]]] = {
        (sat, kind): [] for sat in args.worker_saturation for kind in kinds[:2]}
    for _ in range(args.repeat):
        for sat in args.worker_saturation:
            for kind, workers in zip(kinds[:2], (1, n)):
                evaluator = start_local_cluster(workers, sat)
                try:
                    results[(sat, kind)].append(measure(evaluator, spec, candidates))
                finally:
                    evaluator.close()
        results.setdefault((args.scheduler_saturation, kinds[2]), []).append(
            measure_scheduler(n, args.scheduler_saturation, spec, candidates))
    print(f"\n{'configuration':<30}{'saturation':>11}{'eval/s':>16}{'efficiency':>12}{'overhead ms/eval':>20}"
          f"{'in-eval non-sim ms':>20}{'1000 gens':>12}")
    for (sat, kind), runs in results.items():
        # the scheduler's row against the 1-worker LocalCluster of the first saturation given
        base_runs = results.get((sat, kinds[0])) or results[(args.worker_saturation[0], kinds[0])]
        base = statistics.median(r["evaluations_per_s"] for r in base_runs)
        rate = [r["evaluations_per_s"] for r in runs]
        med = statistics.median(rate)
        eff = med / (runs[0]["workers"] * base)
        over = statistics.median(r["overhead_ms"] for r in runs)
        inner = statistics.median(r["in_evaluation_ms"] for r in runs)
        projected_h = GENERATIONS_PROJECTED * len(candidates) / med / 3600
        print(f"{kind:<30}{sat:>11g}{med:>8.2f} [{min(rate):.2f}–{max(rate):.2f}]{eff:>10.2f}{over:>20.1f}"
              f"{inner:>20.1f}{projected_h:>10.2f} h")
    first = results[(args.worker_saturation[0], kinds[0])][0]
    print(f"\nfalls in the generation: {first['falls']} of {len(candidates)} "
          "(a fall ends its walk early: the walks differ in length)")
    print("targets: parallel efficiency ≥ 0.85 on 2 cores, engine overhead ≤ 5 ms per evaluation")


if __name__ == "__main__":
    main()
