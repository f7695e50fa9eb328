"""Where a cold start's compile time goes, per numba function and per LLVM phase.

Runs ``Simulation(load_parameters(overrides)).run(0.01)`` in a fresh child process with an
empty ``NUMBA_CACHE_DIR`` (a new temporary folder) and prints, for every function numba
compiles (``numba:compile`` events), its inclusive and exclusive CPU time (the process's
``time.process_time``; a shared machine's load hardly changes it, wall time it does) and the
LLVM part of the exclusive time: function passes on each new module, the module optimiser
after the callees' libraries are linked in (numba links every callee's module into its
caller and optimises the whole again) and machine-code emission. Then the whole process's CPU
and wall time (``getrusage`` of the child).

    .venv/bin/python benchmarks/profile_cold_start.py [--integrator ros2w|rk4|ros2w_foh] [--json F]
        [--numba-opt 0-3]

    .venv/bin/python benchmarks/profile_cold_start.py --rounds 3 [--baseline SRC] [--opt-levels 3 2 1]

``--numba-opt N`` sets ``NUMBA_OPT`` in the child (LLVM optimisation level of every function;
numba's default 3). Another tree: ``PYTHONPATH=SRC/src/geyer_sim`` before the command.
``--rounds N``: no profile, only the child's CPU and wall time of N cold starts of each
variant (this tree at each of ``--opt-levels``, and ``--baseline SRC``, another source tree),
interleaved so that the changing load of a shared machine hits all alike; medians.

A benchmark, not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

CHILD = r"""
import json, sys, time
from numba.core import codegen, event

overrides = json.loads(sys.argv[1])
stack, records, llvm = [], [], []
cpu = time.process_time


class Compiles(event.Listener):
    def on_start(self, ev):
        d = ev.data["dispatcher"]
        stack.append({"name": f"{d.py_func.__module__}.{d.py_func.__qualname__}", "cpu0": cpu(),
                      "wall0": time.perf_counter(), "child_cpu": 0.0, "llvm": {}})

    def on_end(self, ev):
        r = stack.pop()
        r["cpu"] = cpu() - r.pop("cpu0")
        r["wall"] = time.perf_counter() - r.pop("wall0")
        if stack:
            stack[-1]["child_cpu"] += r["cpu"]
        records.append(r)


def timed(cls, method, phase):
    original = getattr(cls, method)

    def wrapper(self, *a, **k):
        c0 = cpu()
        try:
            return original(self, *a, **k)
        finally:
            dt = cpu() - c0
            target = stack[-1]["llvm"] if stack else {}
            target[phase] = target.get(phase, 0.0) + dt
            llvm.append((phase, self.name, dt))

    setattr(cls, method, wrapper)


timed(codegen.CPUCodeLibrary, "_optimize_functions", "function passes")
timed(codegen.CPUCodeLibrary, "_optimize_final_module", "module passes")
timed(codegen.JITCodeLibrary, "_finalize_specific", "machine code")
event.register("numba:compile", Compiles())
c0, w0 = cpu(), time.perf_counter()
from geyer_sim.model.parameters import load_parameters
from geyer_sim.model.simulation import Simulation
c1 = cpu()
Simulation(load_parameters(overrides=overrides)).run(0.01)
print(json.dumps({"records": records, "import_cpu": c1 - c0, "total_cpu": cpu() - c0,
                  "total_wall": time.perf_counter() - w0}))
"""

INTEGRATORS = {
    "ros2w": {},
    "ros2w_foh": {"integration.integrator": "ros2w_foh"},
    "rk4": {"integration.integrator": "rk4", "integration.dt_s": 2.5e-5},
}


def profile(overrides: dict, env_extra: dict | None = None) -> dict:
    """One cold start in a fresh child; its records and the child's rusage CPU and wall time."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, **(env_extra or {}))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(overrides)], env=env, check=True,
                             capture_output=True, text=True)
        wall = time.perf_counter() - w0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    result["rusage_cpu"] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    result["rusage_wall"] = wall
    return result


def report(result: dict) -> None:
    print(f"{'function (numba:compile)':58s} {'incl CPU s':>10s} {'excl':>7s} {'fn-pass':>7s} "
          f"{'module':>7s} {'mcode':>7s}")
    for r in sorted(result["records"], key=lambda r: -(r["cpu"] - r["child_cpu"])):
        excl = r["cpu"] - r["child_cpu"]
        if excl < 0.05:
            continue
        ll = r["llvm"]
        print(f"{r['name'][-58:]:58s} {r['cpu']:10.2f} {excl:7.2f} {ll.get('function passes', 0):7.2f} "
              f"{ll.get('module passes', 0):7.2f} {ll.get('machine code', 0):7.2f}")
    records = result["records"]
    llvm_total = sum(sum(r["llvm"].values()) for r in records)
    compile_total = sum(r["cpu"] - r["child_cpu"] for r in records)
    print(f"compile (sum of exclusive) {compile_total:.1f} CPU s, of which LLVM {llvm_total:.1f}; "
          f"import {result['import_cpu']:.1f}; process {result['rusage_cpu']:.1f} CPU s, "
          f"{result['rusage_wall']:.1f} s wall (load {os.getloadavg()[0]:.1f})")


def compare(overrides: dict, rounds: int, opt_levels: list[str], baseline: str | None) -> None:
    variants = {f"this tree, NUMBA_OPT={o}": {"NUMBA_OPT": o} for o in opt_levels}
    if baseline:
        variants[f"{baseline}, NUMBA_OPT=3"] = {"PYTHONPATH": os.path.join(baseline, "src", "geyer_sim")}
    times = {name: [] for name in variants}
    for i in range(rounds):
        for name, env in variants.items():
            r = profile(overrides, env)
            times[name].append((r["rusage_cpu"], r["rusage_wall"]))
            print(f"round {i + 1} {name}: {r['rusage_cpu']:.1f} CPU s, {r['rusage_wall']:.1f} s wall "
                  f"(load {os.getloadavg()[0]:.1f})", flush=True)
    for name, t in times.items():
        cpu = sorted(c for c, _ in t)[len(t) // 2]
        wall = sorted(w for _, w in t)[len(t) // 2]
        print(f"{name}: median {cpu:.1f} CPU s, {wall:.1f} s wall of {len(t)} cold starts "
              f"(range {min(c for c, _ in t):.1f}-{max(c for c, _ in t):.1f} CPU s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--integrator", choices=sorted(INTEGRATORS), default="ros2w")
    parser.add_argument("--json", help="also write the raw records to this file")
    parser.add_argument("--numba-opt", choices=("0", "1", "2", "3"), help="NUMBA_OPT of the child")
    parser.add_argument("--rounds", type=int, help="compare cold starts only, N interleaved rounds")
    parser.add_argument("--baseline", metavar="SRC", help="with --rounds: also this source tree")
    parser.add_argument("--opt-levels", nargs="+", default=["3"], help="with --rounds: NUMBA_OPT values")
    args = parser.parse_args()
    if args.rounds:
        compare(INTEGRATORS[args.integrator], args.rounds, args.opt_levels, args.baseline)
        return
    result = profile(INTEGRATORS[args.integrator], {"NUMBA_OPT": args.numba_opt} if args.numba_opt else None)
    report(result)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
