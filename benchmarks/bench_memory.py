"""Benchmark: peak memory and speed of `geyer-sim simulate --summary` against the walk's length.

Runs ``geyer-sim simulate --duration D --summary F`` in a fresh subprocess per duration and
prints its peak resident memory (``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``) and its
speed (simulated seconds per CPU second of the child, so other load on the machine does not
count; and per wall second), then the long walk's figures relative to the short one.

    .venv/bin/python benchmarks/bench_memory.py [--durations 30 600] [--full-history] [--repeat 3]

Targets (issue 10, item 6): a 1 hour walk (``--durations 30 3600``) stays under 500 MB and
runs as fast per simulated second as a 30 s walk (ratio ≥ 0.95). ``--full-history`` adds
``--plots``, which keeps the whole record (the path of every run before the streamed
summary), for comparison. The speed per simulated second is the walk's own CPU time as
``simulate`` reports it (``walk_cpu_s`` in the summary: the walk and its streamed outputs,
start-up excluded); subtracting a separately measured start-up from a 30 s walk's process
time, which is mostly start-up, moved its speed by ±20 %. ``--repeat N``: the start-up (a
0.1 s walk) and every walk of up to 60 s are run N times, interleaved, and the median kept. A
benchmark, not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

TARGET_PEAK_MB = 500.0
GEYER_SIM = Path(sys.executable).with_name("geyer-sim")


def measure(duration_s: float, full_history: bool) -> dict:
    """One walk in a fresh child; its peak RSS (MB), CPU and wall speed, summary."""
    with tempfile.TemporaryDirectory() as tmp:
        summary = Path(tmp) / "summary.json"
        cmd = [str(GEYER_SIM), "simulate", "--duration", f"{duration_s:g}", "--summary", str(summary),
               "--no-progress"]
        if full_history:
            cmd += ["--plots", str(Path(tmp) / "plots")]
        # a wrapper child per run, so that RUSAGE_CHILDREN's maximum is this walk's alone
        wrapper = (
            "import resource, subprocess, sys, time, json;"
            "t = time.perf_counter(); subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL);"
            "u = resource.getrusage(resource.RUSAGE_CHILDREN);"
            "print(json.dumps({'maxrss_kb': u.ru_maxrss, 'cpu_s': u.ru_utime + u.ru_stime,"
            " 'wall_s': time.perf_counter() - t}))"
        )
        out = subprocess.run([sys.executable, "-c", wrapper, *cmd], check=True, capture_output=True,
                             text=True, env=dict(os.environ))
        usage = json.loads(out.stdout.strip().splitlines()[-1])
        s = json.loads(summary.read_text())
    sim_s = float(s["duration_s"])
    return {
        "duration_s": sim_s,
        "peak_mb": usage["maxrss_kb"] / 1024.0,
        "cpu_s": usage["cpu_s"],
        "rtf_cpu": sim_s / usage["cpu_s"],
        "rtf_wall": sim_s / usage["wall_s"],
        "core_rtf": s["realtime_factor"],  # the compiled loop alone (its wall time)
        "rtf_walk": sim_s / s["walk_cpu_s"],  # the walk and its streamed outputs, in the child's own CPU time
        "fell": s["fell"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", type=float, nargs="+", default=[30.0, 600.0])
    parser.add_argument("--full-history", action="store_true",
                        help="also run each duration with --plots (whole record kept)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of the start-up and of walks ≤ 60 s")
    args = parser.parse_args()
    short = [d for d in args.durations if d <= 60.0]
    runs: dict[float, list[dict]] = {0.1: [], **{d: [] for d in short}}
    for _ in range(max(1, args.repeat)):  # interleaved, so that a change of the VM's speed hits all alike
        for d, done in runs.items():
            done.append(measure(d, False))
    medians = {d: sorted(rs, key=lambda r: r["cpu_s"])[len(rs) // 2] for d, rs in runs.items()}
    base = medians[0.1]  # start-up (imports, cache load)
    print(f"start-up of `simulate` (0.1 s walk): {base['cpu_s']:.2f} CPU s, peak {base['peak_mb']:.1f} MB")
    modes = [False, True] if args.full_history else [False]
    for full in modes:
        label = "full history (--plots)" if full else "streamed summary"
        results = [medians[d] if (d in medians and not full) else measure(d, full) for d in args.durations]
        for r in results:
            print(
                f"{label:24s} {r['duration_s']:7.0f} s walk: peak {r['peak_mb']:7.1f} MB "
                f"({r['peak_mb'] / TARGET_PEAK_MB:.2f} of {TARGET_PEAK_MB:.0f} MB), "
                f"{r['rtf_walk']:5.1f}x real time per CPU s of walking (the summary's walk_cpu_s), "
                f"{r['rtf_cpu']:5.1f}x whole process, {r['rtf_wall']:5.1f}x wall, "
                f"core {r['core_rtf']:5.1f}x; fell={r['fell']}"
            )
        short, long = results[0], results[-1]
        if len(results) > 1:
            print(
                f"{label:24s} long/short: speed per simulated second {long['rtf_walk'] / short['rtf_walk']:.2f} "
                f"(target >= 0.95), peak memory {long['peak_mb'] / short['peak_mb']:.2f}x, "
                f"{(long['peak_mb'] - short['peak_mb']) / (long['duration_s'] - short['duration_s']) * 1e3:.1f} "
                "kB per extra simulated second"
            )


if __name__ == "__main__":
    main()
