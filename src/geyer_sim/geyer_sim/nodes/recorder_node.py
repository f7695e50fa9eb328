"""The recorder node (``ros2 run geyer_sim recorder``, entry point :mod:`.recorder`).

Records topics into a rosbag2 MCAP bag with :class:`geyer_sim.recording.BagWriter`
(readable by ``ros2 bag``, ``rosbags``, Foxglove), from raw CDR (generic
subscriptions, ``raw=True``: nothing is deserialized).

Parameters
  ``bag``          bag directory to create (required; an existing one is refused).
  ``topics``       topics to record; empty (default) = discover every topic under
                   ``namespace`` (the walker's topics and ``assist_torque``) and
                   ``/parameter_events`` (parameter changes: controllers tuned live),
                   re-checked every ``discovery_period`` s of wall time, plus ``/clock``
                   if ``record_clock``.
  ``namespace``    default ``/walker``.
  ``record_clock`` default false (/clock duplicates the stamps of the 1 kHz topics).
  ``compression``  zstd (default), lz4 or none.
  ``log_time``     ``header`` (default): the MCAP log time (rosbag2 receive time) of a
                   message with a std_msgs/Header first (all walker state topics,
                   AssistTorque) or of a Clock is its stamp, i.e. exact simulation time;
                   other messages (markers) get the node's clock at receipt, which is
                   simulation time (``use_sim_time`` defaults to true). ``receive``: the
                   node's clock for every message, like ``ros2 bag record --use-sim-time``.
                   The publish time equals the log time.
QoS: subscriptions are RELIABLE if every publisher offers RELIABLE (else BEST_EFFORT),
KEEP_LAST 1000, VOLATILE; the publishers' offered profiles are stored in the bag.
SIGINT/SIGTERM close the bag (summary, footer, metadata.yaml) and end the node; at exit
a line ``recorder-stats {json}`` on stdout gives the message count per topic.
"""

from __future__ import annotations

import importlib
import json
import sys
import time
from typing import Any

import rclpy
from rcl_interfaces.msg import ParameterType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future

from ..recording import COMPRESSIONS, BagWriter, install_close_on_signal
from . import common as c
from .bag_topics import STAMPED_FIRST, offered_profile, stamp_ns_of_cdr

SKIP_TOPICS = frozenset({"/rosout"})
#: recorded with the namespace's topics: the parameter changes of every node (live tuning)
PARAMETER_EVENTS_TOPIC = "/parameter_events"
SUB_DEPTH = 1000


def message_class(type_name: str) -> Any:
    """``pkg/msg/Name`` -> the Python message class."""
    pkg, _, name = type_name.rpartition("/")
    return getattr(importlib.import_module(pkg.replace("/", ".")), name)


class RecorderNode(c.SimTimeNode):
    """Discovers topics and writes their raw messages to one bag."""

    def __init__(self) -> None:
        super().__init__("recorder")
        d, PT = self.declare_parameter, ParameterType
        self.bag_dir = d("bag", "", c.string_descriptor("bag directory to create (must not exist)")).value
        topics = d("topics", [""], c.typed_descriptor(
            "topics to record; empty = every topic under namespace", PT.PARAMETER_STRING_ARRAY)).value
        self.namespace = d("namespace", "/walker", c.string_descriptor(
            "namespace whose topics are recorded when topics is empty")).value.rstrip("/")
        self.record_clock = d("record_clock", False, c.typed_descriptor(
            "also record /clock", PT.PARAMETER_BOOL)).value
        compression = d("compression", "zstd", c.string_descriptor(
            "chunk compression", COMPRESSIONS)).value
        self.log_time = d("log_time", "header", c.string_descriptor(
            "MCAP log time: header stamp where there is one, or receive time", ("header", "receive"))).value
        self.discovery_period_s = d("discovery_period", 0.5, c.float_descriptor(
            "topic discovery period [s, wall]", 0.05, 60.0)).value
        if not self.bag_dir:
            raise ValueError("bag: give the bag directory to create (-p bag:=DIR)")
        if self.log_time not in ("header", "receive"):
            raise ValueError(f"log_time: got {self.log_time!r}, allowed: header, receive")
        self.explicit_topics = [t if t.startswith("/") else "/" + t for t in topics if t]
        self.writer = BagWriter(self.bag_dir, compression=compression)  # FileExistsError if present
        self._subs: dict[str, Any] = {}
        self._next_discovery = 0.0
        self.get_logger().info(f"recording to {self.bag_dir}")

    def wanted(self, topic: str) -> bool:
        if self.explicit_topics:
            return topic in self.explicit_topics
        if topic == "/clock":
            return self.record_clock
        if topic == PARAMETER_EVENTS_TOPIC:
            return True
        return topic not in SKIP_TOPICS and topic.startswith(self.namespace + "/")

    def discover(self) -> None:
        """Subscribe to wanted topics that appeared since the last call."""
        now = time.monotonic()
        if now < self._next_discovery:
            return
        self._next_discovery = now + self.discovery_period_s
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subs or not self.wanted(topic) or len(types) != 1:
                continue
            infos = self.get_publishers_info_by_topic(topic)
            if not infos:
                continue  # only subscribers so far: wait for a publisher's QoS
            self._subscribe(topic, types[0], infos)

    def _subscribe(self, topic: str, type_name: str, infos: list) -> None:
        try:
            cls = message_class(type_name)
        except (ImportError, AttributeError) as exc:
            self.get_logger().warn(f"not recording {topic}: type {type_name} unavailable ({exc})")
            self._subs[topic] = None
            return
        profiles = [offered_profile(info.qos_profile) for info in infos]
        reliable = all(p.reliability == "reliable" for p in profiles)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=SUB_DEPTH,
            reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.VOLATILE,
        )
        self.writer.add_topic(topic, type_name, profiles)
        stamped = self.log_time == "header" and type_name in STAMPED_FIRST

        def on_message(data: bytes) -> None:
            # (the EventsExecutor of rclpy 9.1 cannot pass MessageInfo: no DDS source time)
            log_ns = stamp_ns_of_cdr(data) if stamped else None
            if log_ns is None:
                log_ns = max(0, self.get_clock().now().nanoseconds)
            if not self.writer.closed:
                self.writer.write(topic, log_ns, data)

        self._subs[topic] = self.create_subscription(cls, topic, on_message, qos, raw=True)
        self.get_logger().info(f"recording {topic} ({type_name})")


def run_recorder(argv: list[str] | None = None) -> int:
    """Init rclpy (own signal handling), record until SIGINT/SIGTERM, close the bag."""
    from rclpy.signals import SignalHandlerOptions

    args = list(sys.argv if argv is None else argv)
    stop = c.StopRequest()
    stop.install()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        try:
            node = RecorderNode()
        except (ValueError, FileExistsError) as exc:
            print(f"recorder: error: {exc}", file=sys.stderr, flush=True)
            return 2
        install_close_on_signal(node.writer)  # closes the bag first, then our StopRequest
        executor = c.make_executor()
        executor.add_node(node)
        while not stop.requested and rclpy.ok():
            node.discover()
            # every callback of the next 50 ms in one call (spin_once: one callback per call, ≈ 40 µs CPU each)
            executor.spin_until_future_complete(Future(), timeout_sec=0.05)
    except SystemExit:
        pass
    finally:
        if node is not None:
            node.writer.close()
            print("recorder-stats " + json.dumps({"bag": str(node.bag_dir),
                                                  "messages": node.writer.message_counts}), flush=True)
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
