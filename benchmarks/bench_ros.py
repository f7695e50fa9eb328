"""ROS benchmark of the walker node (a benchmark, not a test): prints numbers and ratios vs targets.

    .venv/bin/python benchmarks/bench_ros.py [--duration 5] [--repeat 3] [--dt 0]

1. free-running (real_time_factor 0), 1 kHz state publishing, no subscriber: RTF (target >= 10x);
   and for comparison the same on one thread (real_time_factor 1000, never reached: serial);
2. lockstep with an echo controller (another process answering every joint_states with
   zero torque and the same stamp): RTF (target >= 2x) and the state -> torque round trip
   (wait from the end of the tick's publications to the answer) median / p99
   (targets <= 0.5 ms / <= 1.5 ms);
3. real time (real_time_factor 1): CPU share of the walker process (target <= 40 % of a
   core) and tick lateness p99.
The walker's own accounting (``walker-stats``) splits each tick into the core's
``advance`` and the node's publishing, so the publishing overhead per tick is shown
separately from the core's speed. Free-running, the core runs a block of ticks ahead on
a second thread (``geyer_sim.nodes.core_pipeline``): then the core's own time per tick
and the loop's wait for it are printed. ``--dt`` overrides integration.dt_s (0 = parameter file).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "geyer_sim"))

from geyer_sim import ros_env

TARGETS = {"free_rtf": 10.0, "lockstep_rtf": 2.0, "rt_cpu_share": 0.40,
           "round_trip_p50_us": 500.0, "round_trip_p99_us": 1500.0}


def echo_controller(seconds: float) -> None:
    """Child mode: answer every /walker/joint_states with a zero AssistTorque (source 'echo').

    The cheapest possible answer (raw CDR in, pre-serialized CDR out with the state's stamp
    copied), so the lockstep figures measure the walker and DDS, not a controller's Python.
    Both messages begin with a std_msgs/Header: the stamp is bytes 4..12 of either.
    """
    import rclpy
    from geyer_sim.nodes.common import STATE_QOS, make_executor
    from rclpy.serialization import serialize_message
    from rclpy.signals import SignalHandlerOptions
    from rclpy.task import Future
    from sensor_msgs.msg import JointState

    from geyer_msgs.msg import AssistTorque

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("echo")
    pub = node.create_publisher(AssistTorque, "/walker/assist_torque", STATE_QOS)
    out = bytearray(serialize_message(AssistTorque(source="echo", joint_names=["left_hip"], torque=[0.0])))

    def answer(data: bytes) -> None:
        out[4:12] = data[4:12]
        pub.publish(bytes(out))

    node.create_subscription(JointState, "/walker/joint_states", answer, STATE_QOS, raw=True)
    executor = make_executor()
    executor.add_node(node)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_until_future_complete(Future(), timeout_sec=0.1)


def run_walker(env: dict, params: dict, timeout_s: float) -> dict:
    args = [sys.executable, "-u", "-m", "geyer_sim.nodes.walker", "--ros-args"]
    for key, value in params.items():
        args += ["-p", f"{key}:={value}"]
    proc = subprocess.run(args, check=False, env=env, capture_output=True, text=True, timeout=timeout_s)
    for line in proc.stdout.splitlines():
        if line.startswith("walker-stats "):
            return json.loads(line[len("walker-stats "):])
    raise RuntimeError(f"walker gave no stats (exit {proc.returncode}):\n{proc.stdout}\n{proc.stderr}")


def median_run(runs: list[dict], key: str) -> dict:
    """The run whose ``key`` is the median (the lower middle one of an even count)."""
    ordered = sorted(runs, key=lambda r: r[key])
    return ordered[(len(ordered) - 1) // 2]


def ratio(value: float | None, target: float, higher_is_better: bool) -> str:
    if value is None:
        return "n/a"
    r = value / target if higher_is_better else target / value if value else float("inf")
    return f"{r:.2f}x of target ({'met' if r >= 1 else 'NOT met'})"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=5.0, help="simulated seconds per run")
    parser.add_argument("--dt", type=float, default=0.0, help="integration.dt_s override (0 = default)")
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs per scenario; the median run is reported, with the range")
    parser.add_argument("--echo", type=float, default=None, help=argparse.SUPPRESS)
    opts = parser.parse_args()
    if opts.echo is not None:
        echo_controller(opts.echo)
        return 0
    env = ros_env.ros_child_env()
    env.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    base = {"duration": opts.duration}
    if opts.dt:
        base["dt"] = opts.dt
    timeout = 60 + 60 * opts.duration

    def lockstep_run() -> dict:
        echo = subprocess.Popen([sys.executable, __file__, "--echo", str(timeout)], env=env)
        try:
            return run_walker(env, {**base, "real_time_factor": 0.0, "lockstep": "true",
                                    "lockstep_sources": "['echo']"}, timeout)
        finally:
            echo.terminate()
            try:
                echo.wait(timeout=10)
            except subprocess.TimeoutExpired:  # rclpy may ignore SIGTERM
                echo.kill()
                echo.wait()

    runs: dict[str, list[dict]] = {"free": [], "serial": [], "lock": [], "rt": []}
    for _ in range(max(1, opts.repeat)):  # interleaved, so a slow spell of the machine hits all
        runs["free"].append(run_walker(env, {**base, "real_time_factor": 0.0}, timeout))
        # the same on one thread: paced at 1000x, which it cannot reach (the serial loop)
        runs["serial"].append(run_walker(env, {**base, "real_time_factor": 1000.0}, timeout))
        runs["lock"].append(lockstep_run())
        runs["rt"].append(run_walker(env, {**base, "real_time_factor": 1.0}, timeout))
    free = median_run(runs["free"], "real_time_factor")
    serial = median_run(runs["serial"], "real_time_factor")
    lock = median_run(runs["lock"], "real_time_factor")
    rt = median_run(runs["rt"], "cpu_share")

    def per_tick(s: dict) -> str:
        if s.get("pipelined_blocks"):  # the core ran on its own thread (nodes/core_pipeline.py)
            return (f"core {s['core_us_per_tick']:.0f} us per 1 ms tick on its own thread; the node "
                    f"waits {s['advance_us_per_tick']:.0f} us for it + publishes {s['publish_us_per_tick']:.0f} us "
                    f"per tick; cpu {s['cpu_share']:.2f} cores")
        return (f"advance {s['advance_us_per_tick']:.0f} us + publish {s['publish_us_per_tick']:.0f} us "
                f"per 1 ms tick")

    def spread(name: str, key: str, scale: float = 1.0, unit: str = "") -> str:
        values = sorted(scale * r[key] for r in runs[name])
        return f"(runs: {', '.join(f'{v:.2f}{unit}' for v in values)})"

    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
          f"median of {len(runs['free'])} runs of {opts.duration:g} s each")
    print(f"free-running RTF (1 kHz publishing): {free['real_time_factor']:.2f}x  "
          f"[{ratio(free['real_time_factor'], TARGETS['free_rtf'], True)}]  {per_tick(free)}  "
          f"{spread('free', 'real_time_factor', unit='x')}")
    print(f"  the same on one thread (serial):   {serial['real_time_factor']:.2f}x  {per_tick(serial)}  "
          f"{spread('serial', 'real_time_factor', unit='x')}; pipelining gains "
          f"{free['real_time_factor'] / serial['real_time_factor']:.2f}x")
    print(f"lockstep RTF (echo controller):      {lock['real_time_factor']:.2f}x  "
          f"[{ratio(lock['real_time_factor'], TARGETS['lockstep_rtf'], True)}]  misses {lock['lockstep_misses']}  "
          f"{spread('lock', 'real_time_factor', unit='x')}")
    print(f"state->torque round trip median:     {lock['round_trip_p50_us']} us  "
          f"[{ratio(lock['round_trip_p50_us'], TARGETS['round_trip_p50_us'], False)}]")
    print(f"state->torque round trip p99:        {lock['round_trip_p99_us']} us  "
          f"[{ratio(lock['round_trip_p99_us'], TARGETS['round_trip_p99_us'], False)}]")
    print(f"real-time CPU share:                 {100 * rt['cpu_share']:.0f} % of a core  "
          f"[{ratio(rt['cpu_share'], TARGETS['rt_cpu_share'], False)}]  RTF {rt['real_time_factor']:.2f}, "
          f"tick lateness p50 {rt['lateness_p50_us']} us, p99 {rt['lateness_p99_us']} us  "
          f"{spread('rt', 'cpu_share', 100.0, ' %')}")
    print(f"  core share of real time: {rt['advance_us_per_tick'] / 10:.0f} % of a core; "
          f"publishing {rt['publish_us_per_tick'] / 10:.0f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
