"""Cost of headless recording and of analysing long bags (a benchmark, not a test).

    .venv/bin/python benchmarks/bench_recording.py [--durations 30 300] [--repeat 3]
        [--analyze-duration 600] [--geyer-sim PATH]

1. ``geyer-sim simulate --duration D`` with and without ``--record DIR`` for each D,
   alternating ``--repeat`` times (a slow spell of the machine hits both): median wall time
   and peak RSS of each, and the recording's share of the unrecorded run's wall time
   (target: at most 25 %).
2. ``geyer-sim analyze BAG`` of a bag of ``--analyze-duration`` s (recorded once, before the
   timing, with the same ``geyer-sim``): wall time and peak RSS (targets: at most 30 s and
   1 GB for a 10-minute bag).

Every command is a fresh process (imports and the numba cache load included, as a user
sees it); peak RSS is the child's own ``ru_maxrss`` and CPU its user + system time
(``os.wait4``; on a loaded machine the CPU share is the steadier figure). ``--geyer-sim`` runs
another installation, e.g. the code before a change, for before/after numbers.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_RECORD_SHARE = 0.25
TARGET_ANALYZE_S = 30.0
TARGET_ANALYZE_RSS_MB = 1024.0


def run(cmd: list[str]) -> tuple[float, float, float]:
    """(wall s, peak RSS MB, CPU s) of one command; its output is discarded, a failure raises."""
    with tempfile.TemporaryFile() as stderr:  # a file, not a pipe: a progress bar never blocks
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=stderr)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        stderr.seek(0)
        err = stderr.read().decode(errors="replace")
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{cmd} exited {proc.returncode}:\n{err[-2000:]}")
    return wall, usage.ru_maxrss / 1024.0, usage.ru_utime + usage.ru_stime


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", type=float, nargs="*", default=[30.0, 300.0], metavar="S",
                        help="walk lengths to time with and without --record (none: only analyze)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per case (median printed)")
    parser.add_argument("--analyze-duration", type=float, default=600.0, metavar="S",
                        help="length of the analysed bag, s (0: skip)")
    parser.add_argument("--analyze-bag", type=Path, default=None, metavar="BAG",
                        help="analyse this bag instead of recording one")
    parser.add_argument("--geyer-sim", default=str(ROOT / ".venv" / "bin" / "geyer-sim"), metavar="PATH")
    args = parser.parse_args()
    exe = args.geyer_sim
    print(f"{exe}; {os.cpu_count()} CPUs, load {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        for duration in args.durations:
            plain, recorded = [], []
            base = [exe, "simulate", "--duration", f"{duration:g}", "--no-progress"]
            for k in range(max(1, args.repeat)):
                plain.append(run(base))
                bag = Path(tmp) / f"bag_{duration:g}_{k}"
                recorded.append(run([*base, "--record", str(bag)]))
                size_mb = sum(p.stat().st_size for p in bag.iterdir()) / 1e6
                shutil.rmtree(bag)
            p_wall, r_wall = statistics.median(w for w, _, _ in plain), statistics.median(w for w, _, _ in recorded)
            p_rss, r_rss = max(m for _, m, _ in plain), max(m for _, m, _ in recorded)
            p_cpu, r_cpu = statistics.median(c for *_, c in plain), statistics.median(c for *_, c in recorded)
            share = (r_wall - p_wall) / p_wall
            print(f"simulate {duration:g} s: {p_wall:.1f} s wall, {p_rss:.0f} MB peak; with --record "
                  f"{r_wall:.1f} s, {r_rss:.0f} MB ({size_mb:.0f} MB bag): recording costs {100 * share:+.0f} % "
                  f"of the run (target <= {100 * TARGET_RECORD_SHARE:.0f} %: "
                  f"{'ok' if share <= TARGET_RECORD_SHARE else 'MISSED'}; runs: "
                  f"{', '.join(f'{w:.1f}' for w, *_ in plain)} / {', '.join(f'{w:.1f}' for w, *_ in recorded)} s); "
                  f"CPU {p_cpu:.1f} s / {r_cpu:.1f} s ({100 * (r_cpu - p_cpu) / p_cpu:+.0f} %)")
        if args.analyze_duration > 0 or args.analyze_bag is not None:
            bag = args.analyze_bag
            if bag is None:
                bag = Path(tmp) / "long_bag"
                wall, _, _ = run([exe, "simulate", "--duration", f"{args.analyze_duration:g}", "--no-progress",
                               "--record", str(bag)])
                print(f"recorded {args.analyze_duration:g} s in {wall:.0f} s")
            size_mb = sum(p.stat().st_size for p in Path(bag).iterdir()) / 1e6
            wall, rss, cpu = run([exe, "analyze", str(bag), "--out", str(Path(tmp) / "report")])
            print(f"analyze ({size_mb:.0f} MB bag): {wall:.1f} s wall (target <= {TARGET_ANALYZE_S:g} s: "
                  f"{'ok' if wall <= TARGET_ANALYZE_S else 'MISSED'}), {rss:.0f} MB peak (target <= "
                  f"{TARGET_ANALYZE_RSS_MB:g} MB: {'ok' if rss <= TARGET_ANALYZE_RSS_MB else 'MISSED'}), "
                  f"{cpu:.1f} s CPU")
    return 0


if __name__ == "__main__":
    sys.exit(main())
