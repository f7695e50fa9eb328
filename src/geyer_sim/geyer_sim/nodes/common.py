"""Helpers shared by the geyer_sim nodes: QoS profiles, parameter descriptors, executor,
signal handling, time stamps, and a node on the walker's /clock by default.

QoS (written down once, used by the walker, recorder and the controllers' node base):

* ``STATE_QOS`` — joint_states, grf/*, gait_phase, muscles, status, assist_torque:
  RELIABLE, KEEP_LAST 1000, VOLATILE. Reliable so that lockstep never loses a tick
  silently (a lost joint_states would be a lockstep miss, a lost AssistTorque a wrong
  torque). A reliable KEEP_LAST writer never blocks on slow readers: it overwrites its
  oldest unacknowledged sample, so a reader whose transport stalls longer than the
  history loses those samples for good. Depth 1000 keeps 1 s at 1 kHz for the repair:
  with 100, the demo graph (walker + AFO + recorder on 2 saturated cores) lost 9–12
  consecutive samples of every state topic in the recorder's bag; with 1000 none. Readers
  that must not lose anything use a deep history too (the recorder: 1000). Best-effort
  subscribers (e.g. a plotting tool) are compatible with these publishers.
* ``CLOCK_QOS`` — /clock: RELIABLE, KEEP_LAST 1 (only the latest time matters;
  compatible with rclpy's best-effort /clock subscription).
* ``MARKERS_QOS`` — markers: RELIABLE, KEEP_LAST 1 (RViz's default subscription is
  reliable; an old frame is useless).
* ``PARAMETER_EVENTS_QOS`` — /parameter_events: rclpy's own profile for it (RELIABLE,
  KEEP_LAST 1000, VOLATILE), what every node publishes its parameter changes with.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Sequence
from typing import Any

from builtin_interfaces.msg import Time
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
)
from rclpy.time_source import USE_SIM_TIME_NAME


class SimTimeNode(Node):
    """A ``Node`` whose ``use_sim_time`` defaults to true (the walker publishes /clock).

    rclpy's TimeSource declares ``use_sim_time`` (default false) while ``Node.__init__`` runs;
    this node declares it true instead, unless the command line or a parameter file set it.
    Declared, not set afterwards: a set is a ``changed_parameters`` event on
    /parameter_events at start, which a recorder that had discovered the node in time kept
    as a parameter change at t = 0 and one that discovered it later did not
    (tests/test_walker_record.py saw both).
    """

    def declare_parameter(self, name: str, value: Any = None, descriptor: Any = None,
                          ignore_override: bool = False) -> Any:
        if name == USE_SIM_TIME_NAME and value is False and not self.has_parameter(name):
            value = True  # an override (command line, parameter file) still wins below
        return super().declare_parameter(name, value, descriptor, ignore_override)


STATE_DEPTH = 1000  # samples (1 s at 1 kHz); the headless bag writer offers the same
STATE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=STATE_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
)
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE,
)
MARKERS_QOS = CLOCK_QOS
PARAMETER_EVENTS_QOS = qos_profile_parameter_events


def float_descriptor(
    text: str, low: float, high: float, *, read_only: bool = True
) -> ParameterDescriptor:
    """Descriptor of a double parameter in [low, high]."""
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_DOUBLE, description=text, read_only=read_only,
        floating_point_range=[FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)],
    )


def int_descriptor(text: str, low: int, high: int, *, read_only: bool = True) -> ParameterDescriptor:
    """Descriptor of an integer parameter in [low, high]."""
    return ParameterDescriptor(
        type=ParameterType.PARAMETER_INTEGER, description=text, read_only=read_only,
        integer_range=[IntegerRange(from_value=int(low), to_value=int(high), step=1)],
    )


def string_descriptor(
    text: str, choices: Sequence[str] | None = None, *, read_only: bool = True
) -> ParameterDescriptor:
    desc = ParameterDescriptor(
        type=ParameterType.PARAMETER_STRING, description=text, read_only=read_only
    )
    if choices:
        desc.additional_constraints = "one of: " + ", ".join(choices)
    return desc


def typed_descriptor(text: str, param_type: int, *, read_only: bool = True, **extra: Any) -> ParameterDescriptor:
    return ParameterDescriptor(type=param_type, description=text, read_only=read_only, **extra)


def stamp_of_ns(time_ns: int) -> Time:
    """builtin_interfaces/Time of integer nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(time_ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def ns_of_stamp(stamp: Time) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def make_executor() -> Any:
    """rclpy's EventsExecutor (rclpy.experimental), else the SingleThreadedExecutor."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor()
    return EventsExecutor()


class StopRequest:
    """SIGINT/SIGTERM handlers that ask a loop to stop; a later repeat exits at once.

    rclpy is initialised without its own signal handlers (``SignalHandlerOptions.NO``),
    so the loop decides when to stop and can finish cleanly (close files, log stats).
    The loop must poll :attr:`requested` at least every few tens of milliseconds.
    Repeats within ``REPEAT_GRACE_S`` of the first signal are ignored: Ctrl-C under
    ``ros2 launch`` delivers SIGINT twice (from the terminal and from launch), and launch
    escalates to SIGTERM by itself after 5 s.
    """

    REPEAT_GRACE_S = 2.0

    def __init__(self) -> None:
        self.signum: int | None = None
        self._event = threading.Event()
        self._first_s = 0.0

    @property
    def requested(self) -> bool:
        return self._event.is_set()

    def set(self) -> None:
        self._event.set()

    def install(self, signals: Sequence[int] = (signal.SIGINT, signal.SIGTERM)) -> None:
        for signum in signals:
            signal.signal(signum, self._handler)

    def _handler(self, signum: int, frame: Any) -> None:
        if self._event.is_set():
            if time.monotonic() - self._first_s < self.REPEAT_GRACE_S:
                return  # the same stop request delivered twice
            raise SystemExit(128 + signum)  # asked again later: no more waiting
        self.signum = signum
        self._first_s = time.monotonic()
        self._event.set()
