"""A recorded walker bag → :class:`~geyer_sim.analysis.gait_data.GaitData` (and stick-figure frames).

    from geyer_sim.analysis.bag_data import read_gait_data
    data = read_gait_data("out/walk_bag")          # namespace found from the topics

Reads rosbag2 bags written by the project's recorder, by ``geyer-sim simulate --record``
(:mod:`geyer_sim.recording.headless`) and by ``ros2 bag record`` of the walker topics:
complete MCAP files through their index into NumPy columns
(:func:`geyer_sim.recording.bag_columns.read_columns`: the numbers of decoding every
message, ≈ 1 µs a message instead of 30-200), crash-truncated MCAP files through
:func:`geyer_sim.recording.read_messages`, other storage (sqlite3) through ``rosbags`` if
installed, both message by message. Decoding uses the schemas in the bag.
``window_s=(start, end)`` keeps the samples stamped within it; where the log times are the
stamps (the walker's and the headless bags) only the chunks of the window are read.

Time base: ``header.stamp`` (simulation time) of ``joint_states``; the other state topics
are matched to it by stamp (zero-order hold if a sample is missing), so a wall-clock
``ros2 bag record`` gives the same arrays as a sim-time one. If the walker was reset
during the recording (stamps jump back), only the part after the last reset is used.

Fields:

* joint angles / velocities / muscle torques: ``joint_states`` position / velocity /
  effort, looked up by joint name; trunk pitch in ``extra["trunk_pitch_rad"]``;
* GRF: ``grf/left``, ``grf/right`` force x (forward), y (up);
* stance: ``gait_phase.stance`` (ground truth);
* muscles (optional): ``muscles`` stimulation, activation, metabolic power, force;
* assistance (optional): ``assist_torque`` summed over sources; each source's latest
  command (stamp t_k) acts over (t_k, t_k + …] until the next one and drops to zero
  once older than ``assist_timeout_s`` (the walker's default 0.1 s), as the walker's
  mixer does; the sample at t carries the torque that acted over the interval ending at
  t, like ``SimulationResult.assist_torque_nm``; zeros without the topic;
* hip x: the first point of the stick figure (marker id 0 of ``markers``, the hip),
  ≈ 30 Hz, interpolated (PCHIP) to the joint_states times; without markers,
  ``status.distance`` (10 Hz, hip travel since the start) the same way;
  ``extra["hip_x_source"]`` says which (a few mm of interpolation error either way);
* outcome (fell, cause, time) from the last ``status``; body mass, integrator, dt and
  wall time from the bag's ``custom_data`` (written by the headless recorder), else
  ``body_mass_kg`` (default 80 kg, Geyer & Herr 2010).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .gait_data import DEFAULT_BODY_MASS_KG, GRAVITY_M_S2, GaitData

REQUIRED_TOPICS = ("joint_states", "grf/left", "grf/right", "gait_phase")
OPTIONAL_TOPICS = ("muscles", "assist_torque", "status", "markers")
ASSIST_TIMEOUT_S = 0.1  # walker parameter assist_timeout (default)
JOINT_STATES_TYPE = "sensor_msgs/msg/JointState"


class BagDataError(ValueError):
    """The bag is missing, unreadable or lacks walker topics (message names them)."""


@dataclass
class BagInfo:
    """Topics of a bag and its metadata ``custom_data``."""

    path: Path
    topics: dict[str, str]  # name -> type
    counts: dict[str, int]
    custom_data: dict[str, str] = field(default_factory=dict)
    storage: str = "mcap"
    log_range_ns: tuple[int, int] | None = None  # first and last log time (complete MCAP files)


def _metadata(path: Path) -> dict[str, Any]:
    from geyer_sim.recording.metadata import read_metadata

    data = read_metadata(path) if path.is_dir() else None
    if data is None:
        return {}
    return data.get("rosbag2_bagfile_information", data)


def _use_rosbags(path: Path) -> bool:
    return path.is_dir() and not list(path.glob("*.mcap")) and bool(list(path.glob("*.db3")))


def bag_info(bag: str | os.PathLike[str]) -> BagInfo:
    """Topics, message counts and custom data of a bag; BagDataError if there is none."""
    path = Path(bag)
    if not path.exists():
        raise BagDataError(f"bag not found: {path}")
    meta = _metadata(path)
    custom = {str(k): str(v) for k, v in (meta.get("custom_data") or {}).items()}
    if _use_rosbags(path):
        from rosbags.highlevel import AnyReader

        with AnyReader([path]) as reader:
            topics = {c.topic: c.msgtype for c in reader.connections}
            counts = {c.topic: c.msgcount for c in reader.connections}
        return BagInfo(path, topics, counts, custom, "sqlite3")
    from mcap.reader import make_reader

    from geyer_sim.recording.bag_reader import has_summary, mcap_files

    files = mcap_files(path)
    if not files:
        raise BagDataError(f"not a rosbag2 bag (no .mcap or .db3 file): {path}")
    topics: dict[str, str] = {}
    counts: dict[str, int] = {}
    ranges: list[tuple[int, int]] = []
    for f in files:
        if has_summary(f):
            with open(f, "rb") as stream:
                summary = make_reader(stream).get_summary()
            stats = summary.statistics.channel_message_counts if summary.statistics else {}
            if summary.statistics and summary.statistics.message_count:
                ranges.append((summary.statistics.message_start_time, summary.statistics.message_end_time))
            for cid, ch in summary.channels.items():
                schema = summary.schemas.get(ch.schema_id)
                topics[ch.topic] = schema.name if schema else ""
                counts[ch.topic] = counts.get(ch.topic, 0) + int(stats.get(cid, 0))
        else:  # truncated: count by streaming
            from geyer_sim.recording import read_messages

            for m in read_messages(f):
                topics.setdefault(m.topic, m.type)
                counts[m.topic] = counts.get(m.topic, 0) + 1
    complete = len(ranges) == len(files)
    log_range = (min(r[0] for r in ranges), max(r[1] for r in ranges)) if complete and ranges else None
    return BagInfo(path, topics, counts, custom, "mcap", log_range)


def find_namespace(info: BagInfo, namespace: str | None = None) -> str:
    """The walker namespace ("/walker") from the JointState topic, or check the one given."""
    if namespace is not None:
        ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
        if f"{ns}/joint_states" not in info.topics:
            raise BagDataError(
                f"bag {info.path} has no topic {ns}/joint_states (topics: {', '.join(sorted(info.topics))})"
            )
        return ns
    found = sorted(
        name[: -len("/joint_states")] for name, kind in info.topics.items()
        if name.endswith("/joint_states") and kind.replace("/msg/", "/") == "sensor_msgs/JointState"
    )
    if not found:
        raise BagDataError(
            f"bag {info.path} has no walker joint_states topic (sensor_msgs/msg/JointState); "
            f"topics: {', '.join(sorted(info.topics)) or 'none'}"
        )
    return "/walker" if "/walker" in found else found[0]


def require_topics(info: BagInfo, ns: str, names: Iterable[str]) -> None:
    missing = [f"{ns}/{n}" for n in names if f"{ns}/{n}" not in info.topics or not info.counts.get(f"{ns}/{n}", 1)]
    if missing:
        raise BagDataError(
            f"bag {info.path} lacks the topic(s) {', '.join(missing)} "
            f"(has: {', '.join(sorted(info.topics)) or 'none'})"
        )


def iter_decoded(bag: Path, topics: Iterable[str]) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time ns, decoded message) of the wanted topics, in file order."""
    wanted = set(topics)
    if _use_rosbags(bag):
        from rosbags.highlevel import AnyReader

        with AnyReader([bag]) as reader:
            conns = [c for c in reader.connections if c.topic in wanted]
            for conn, log_ns, raw in reader.messages(connections=conns):
                yield conn.topic, log_ns, reader.deserialize(raw, conn.msgtype)
        return
    from geyer_sim.recording import read_messages

    for m in read_messages(bag, topics=wanted, decode=True):
        if m.message is not None:
            yield m.topic, m.timestamp_ns, m.message


def _ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _hold_index(source_ns: np.ndarray, target_ns: np.ndarray) -> np.ndarray:
    """Index of the latest source sample at or before each target time (0 before the first)."""
    return np.clip(np.searchsorted(source_ns, target_ns, side="right") - 1, 0, None)


def _by_name(names: list[str], wanted: tuple[str, ...], topic: str) -> np.ndarray:
    index = {n: i for i, n in enumerate(names)}
    missing = [n for n in wanted if n not in index]
    if missing:
        raise BagDataError(f"{topic}: names {missing} missing (has {names})")
    return np.array([index[n] for n in wanted])


def _interpolate(t_src: np.ndarray, x_src: np.ndarray, t: np.ndarray) -> np.ndarray:
    from scipy.interpolate import PchipInterpolator

    if len(t_src) < 2:
        return np.full(len(t), x_src[0] if len(x_src) else math.nan)
    return PchipInterpolator(t_src, x_src, extrapolate=True)(t)


def summed_assist_torque_nm(
    time_s: np.ndarray,
    commands: dict[str, tuple[np.ndarray, np.ndarray]],
    timeout_s: float = ASSIST_TIMEOUT_S,
) -> np.ndarray:
    """(n, 6) sum over sources of the command acting over the interval ending at each time.

    ``commands``: source → (stamps s (m,), torques (m, 6)). A command stamped t_k acts from
    t_k on; the sample at t gets the latest command stamped strictly before t, if it is
    not older than ``timeout_s``.
    """
    out = np.zeros((len(time_s), 6))
    for stamps, torques in commands.values():
        if not len(stamps):
            continue
        idx = np.searchsorted(stamps, time_s - 1e-9, side="right") - 1
        ok = idx >= 0
        ok[ok] &= (time_s[ok] - stamps[idx[ok]]) <= timeout_s + 1e-9
        out[ok] += torques[idx[ok]]
    return out


#: What ``read_gait_data(fields=...)`` keeps: "all" fields of GaitData, or only those the
#: report's figures and tables use ("report": no muscle stimulation, muscle force, trunk pitch).
FIELD_SETS = ("all", "report")
_STAMP = ("header.stamp.sec", "header.stamp.nanosec")
_MARKER_FIELDS = ("markers[0].id", "markers[0].header.stamp.sec", "markers[0].header.stamp.nanosec",
                  "markers[0].points[0].x")


class _Topic(dict):
    """One topic's arrays: ``t`` (stamps, ns) and named (n, …) arrays; ``names`` where the
    message carries a name list."""


def _wanted_fields(fields: str) -> dict[str, tuple[str, ...]]:
    muscles = ("activation", "metabolic_power") if fields == "report" else (
        "stimulation", "activation", "metabolic_power", "force")
    return {
        "joint_states": (*_STAMP, "position", "velocity", "effort"),
        "grf/left": (*_STAMP, "wrench.force.x", "wrench.force.y"),
        "grf/right": (*_STAMP, "wrench.force.x", "wrench.force.y"),
        "gait_phase": (*_STAMP, "stance"),
        "muscles": (*_STAMP, *muscles),
        "status": (*_STAMP, "fallen", "fall_time", "distance"),
        "markers": _MARKER_FIELDS,
        "assist_torque": (*_STAMP, "torque"),
    }


def _from_columns(key: str, col: Any) -> _Topic | None:
    """A topic's arrays from :func:`geyer_sim.recording.bag_columns.read_columns`; None if
    its messages do not fit the fixed layout this needs (then they are decoded)."""
    from geyer_sim.model.sensors import JOINT_NAMES
    from geyer_sim.recording.bag_columns import stamp_ns

    f = col.fields
    if key == "markers":
        x = f["markers[0].points[0].x"][:, 0] if f["markers[0].points[0].x"].shape[1] else None
        if x is None or np.any(f["markers[0].id"][:, 0] != 0) or np.any(np.isnan(x)):
            return None  # the stick figure is not the first marker everywhere
        return _Topic(t=stamp_ns(col, "markers[0].header.stamp"), x=x)
    out = _Topic(t=stamp_ns(col))
    if key == "assist_torque":
        torque = np.zeros((len(out["t"]), 6))
        values = f["torque"]
        sources = np.empty(len(torque), dtype=object)
        for n, example in enumerate(col.examples):
            rows = col.layout == n
            if not rows.any():
                continue
            sources[rows] = str(example.source)
            for i, joint in enumerate(example.joint_names):
                if joint in JOINT_NAMES and i < values.shape[1]:
                    tau = values[rows, i]
                    torque[rows, JOINT_NAMES.index(joint)] += np.where(np.isfinite(tau), tau, 0.0)
        out.update(torque=torque, source=sources)
        return out
    for path, column in f.items():
        if path not in _STAMP:
            out[path.rsplit(".", 1)[-1] if key.startswith("grf/") else path] = column
    if key in ("joint_states", "muscles"):
        out["names"] = list(col.examples[int(col.layout[0])].name)
        if any(list(col.examples[int(n)].name) != out["names"] for n in np.unique(col.layout)):
            return None
    if key.startswith("grf/"):
        out["force"] = np.stack((out.pop("x")[:, 0], out.pop("y")[:, 0]), axis=1)
    if key == "status":
        out["fallen"] = out["fallen"][:, 0]
        out["fall_time"], out["distance"] = out["fall_time"][:, 0], out["distance"][:, 0]
        out["last"] = col.last
    return out


def _from_messages(key: str, messages: list[Any], fields: str) -> _Topic:
    """A topic's arrays from decoded messages (the path for truncated and sqlite3 bags)."""
    from geyer_sim.model.sensors import JOINT_NAMES

    if key == "markers":
        t, x = [], []
        for msg in messages:
            stick = [m for m in msg.markers if int(m.id) == 0 and len(m.points)]
            if stick:
                t.append(_ns(stick[0].header.stamp))
                x.append(float(stick[0].points[0].x))
        return _Topic(t=np.array(t, dtype=np.int64), x=np.array(x, dtype=float))
    out = _Topic(t=np.array([_ns(m.header.stamp) for m in messages], dtype=np.int64))
    if key == "joint_states":
        names = list(messages[0].name) if messages else []
        out["names"] = names
        for name in ("position", "velocity", "effort"):
            out[name] = np.array([np.asarray(getattr(m, name), float) if len(getattr(m, name))
                                  else np.full(len(names), np.nan) for m in messages]).reshape(len(messages), -1)
    elif key.startswith("grf/"):
        out["force"] = np.array([(float(m.wrench.force.x), float(m.wrench.force.y)) for m in messages]).reshape(-1, 2)
    elif key == "gait_phase":
        out["stance"] = np.array([(bool(m.stance[0]), bool(m.stance[1])) for m in messages], dtype=bool).reshape(-1, 2)
    elif key == "muscles":
        out["names"] = list(messages[0].name) if messages else []
        for name in _wanted_fields(fields)["muscles"][2:]:
            out[name] = np.array([np.asarray(getattr(m, name), float) for m in messages])
    elif key == "status":
        out["fallen"] = np.array([bool(m.fallen) for m in messages], dtype=bool)
        out["fall_time"] = np.array([float(m.fall_time) for m in messages])
        out["distance"] = np.array([float(m.distance) for m in messages])
        out["causes"] = [str(m.fall_cause) for m in messages]
    else:  # assist_torque
        torque = np.zeros((len(messages), 6))
        for k, msg in enumerate(messages):
            for joint, tau in zip(msg.joint_names, msg.torque, strict=False):
                if joint in JOINT_NAMES and math.isfinite(float(tau)):
                    torque[k, JOINT_NAMES.index(joint)] += float(tau)
        out.update(torque=torque, source=np.array([str(m.source) for m in messages], dtype=object))
    return out


def _select(topic: _Topic, rows: np.ndarray) -> _Topic:
    out = _Topic(topic)
    for name, value in topic.items():
        if isinstance(value, np.ndarray) and len(value) == len(topic["t"]):
            out[name] = value[rows]
        elif name == "causes":
            out[name] = [value[i] for i in (np.flatnonzero(rows) if rows.dtype == bool else rows)]
    return out


def _clean(topic: _Topic) -> tuple[_Topic, bool]:
    """After the last reset (stamps jump back) only, the last of equal stamps: (topic, was_reset)."""
    t = topic["t"]
    reset = False
    keep = np.arange(len(t))
    if len(t) > 1:
        back = np.flatnonzero(np.diff(t) < 0)
        if len(back):
            keep, reset = keep[int(back[-1]) + 1 :], True
    if len(keep) > 1:  # keep the last of equal stamps (e.g. the final status twice)
        tk = t[keep]
        keep = keep[np.append(np.diff(tk) != 0, True)]
    return (_select(topic, keep) if len(keep) != len(t) else topic), reset


def _in_window(topic: _Topic, window_ns: tuple[int, int] | None, before_ns: int = 0) -> _Topic:
    if window_ns is None:
        return topic
    t = topic["t"]
    rows = (t >= window_ns[0] - before_ns) & (t <= window_ns[1])
    return topic if rows.all() else _select(topic, rows)


def _read_topics(
    info: BagInfo, ns: str, fields: str, window_ns: tuple[int, int] | None,
    progress: Any = None,
) -> tuple[dict[str, _Topic], str]:
    """Every walker topic of the bag as arrays (the MCAP index where possible); and how."""
    from geyer_sim.recording.bag_columns import ColumnsUnavailable, read_columns

    wanted = {key: paths for key, paths in _wanted_fields(fields).items() if f"{ns}/{key}" in info.topics}
    topics: dict[str, _Topic] = {}
    how = "mcap index (columns)"
    if not _use_rosbags(info.path):
        margin = int(ASSIST_TIMEOUT_S * 1e9) + 1
        # skip chunks outside the window only where log times are the stamps
        by_log_time = window_ns is not None and _stamp_range(info, ns)[2]
        try:
            columns = read_columns(
                info.path, {f"{ns}/{k}": v for k, v in wanted.items()},
                start_ns=window_ns[0] - margin if by_log_time else None,
                end_ns=window_ns[1] + margin if by_log_time else None, progress=progress)
        except ColumnsUnavailable:
            columns = None
        if columns is not None:
            for key in wanted:
                col = columns.get(f"{ns}/{key}")
                if col is not None:
                    topic = _from_columns(key, col)
                    if topic is not None:
                        topics[key] = topic
    slow = [key for key in wanted if key not in topics and info.counts.get(f"{ns}/{key}", 1)]
    if slow:
        how = "decoded message by message" if len(slow) == len(wanted) else f"mcap index; decoded: {', '.join(slow)}"
        messages: dict[str, list[Any]] = {key: [] for key in slow}
        for topic, _log_ns, msg in iter_decoded(info.path, [f"{ns}/{k}" for k in slow]):
            messages[topic[len(ns) + 1 :]].append(msg)
        for key in slow:
            topics[key] = _from_messages(key, messages[key], fields)
    return topics, how


def _stamp_range(info: BagInfo, ns: str) -> tuple[int, int, bool]:
    """(first, last ``joint_states`` stamp in ns, logged in simulation time): from the first
    and last chunks only where the index allows (log time = stamp: the walker's and the
    headless recorder's bags; then a window may skip chunks by log time)."""
    from geyer_sim.recording.bag_columns import (
        ColumnsUnavailable,
        read_columns,
        stamp_ns,
    )

    topic = f"{ns}/joint_states"
    if info.log_range_ns is not None and not _use_rosbags(info.path):
        try:
            ends = []
            for at in info.log_range_ns:
                col = read_columns(info.path, {topic: _STAMP}, start_ns=at, end_ns=at)[topic]
                ends.append((stamp_ns(col), col.log_time_ns))
            (first_stamps, first_logs), (last_stamps, last_logs) = ends
            sim_time = bool(np.array_equal(first_stamps, first_logs) and np.array_equal(last_stamps, last_logs))
            if sim_time:
                return int(first_stamps.min()), int(last_stamps.max()), True
        except (ColumnsUnavailable, KeyError):
            pass
    t = np.array([_ns(m.header.stamp) for _, _, m in iter_decoded(info.path, [topic])], dtype=np.int64)
    if not len(t):
        raise BagDataError(f"bag {info.path}: {topic} has no messages")
    return int(t.min()), int(t.max()), False


def bag_time_range_s(bag: str | os.PathLike[str], namespace: str | None = None) -> tuple[float, float]:
    """First and last ``joint_states`` stamp of a bag, s (for checking ``--window``)."""
    info = bag_info(bag)
    first, last, _ = _stamp_range(info, find_namespace(info, namespace))
    return first * 1e-9, last * 1e-9


def read_gait_data(
    bag: str | os.PathLike[str],
    *,
    namespace: str | None = None,
    body_mass_kg: float | None = None,
    assist_timeout_s: float = ASSIST_TIMEOUT_S,
    window_s: tuple[float, float] | None = None,
    fields: str = "all",
    progress: Any = None,
) -> GaitData:
    """Build :class:`GaitData` from a walker bag (see the module docstring for the mapping).

    ``window_s`` = (start, end): only the samples stamped within it (s, sim time; the
    assistance commands from ``assist_timeout_s`` before). ``fields``: one of
    :data:`FIELD_SETS`. ``progress(fraction)``: called while reading.
    """
    from geyer_sim.model.sensors import JOINT_NAMES, MUSCLE_NAMES

    if fields not in FIELD_SETS:
        raise ValueError(f"fields: got {fields!r}, allowed: {', '.join(FIELD_SETS)}")
    info = bag_info(bag)
    ns = find_namespace(info, namespace)
    require_topics(info, ns, REQUIRED_TOPICS)
    window_ns = None if window_s is None else (round(window_s[0] * 1e9), round(window_s[1] * 1e9))
    raw, how = _read_topics(info, ns, fields, window_ns, progress)

    notes: list[str] = []
    topics: dict[str, _Topic] = {}
    reset = False
    for key, topic in raw.items():
        cleaned, was_reset = _clean(topic)
        if key == "joint_states":
            reset = was_reset
        # commands acting in the window may be stamped up to the timeout before it
        before = int(assist_timeout_s * 1e9) + 1 if key == "assist_torque" else 0
        topics[key] = _in_window(cleaned, window_ns, before)
    joints = topics["joint_states"]
    t_ns = joints["t"]
    if len(t_ns) < 2:
        raise BagDataError(f"bag {info.path}: {ns}/joint_states has fewer than 2 messages"
                           + (" in the window" if window_s is not None else ""))
    if reset:
        notes.append("walker reset during the recording: only the part after the last reset is used")
    if window_s is not None:
        notes.append(f"window {window_s[0]:g}–{window_s[1]:g} s of the bag")
    time_s = t_ns * 1e-9
    js_names = joints["names"]
    cols = _by_name(js_names, tuple(JOINT_NAMES), f"{ns}/joint_states")
    pos = joints["position"]

    def full_width(values: np.ndarray) -> np.ndarray:
        return values if values.shape[1] else np.full((len(values), len(js_names)), np.nan)

    vel, eff = full_width(joints["velocity"]), full_width(joints["effort"])
    extra: dict[str, Any] = {"namespace": ns, "bag": str(info.path), "notes": notes,
                             "topics": dict(info.counts), "read": how}
    if "trunk_pitch" in js_names and fields == "all":
        extra["trunk_pitch_rad"] = pos[:, js_names.index("trunk_pitch")]

    def aligned(key: str) -> tuple[np.ndarray | None, _Topic]:
        """(index of the sample held at each joint_states stamp, or None where the topic has
        exactly those stamps, topic)."""
        topic = topics.pop(key)  # freed once used
        if not len(topic["t"]):
            raise BagDataError(f"bag {info.path}: {ns}/{key} has no messages")
        same = len(topic["t"]) == len(t_ns) and np.array_equal(topic["t"], t_ns)
        return (None if same else _hold_index(topic["t"], t_ns)), topic

    def pick(values: np.ndarray, idx: np.ndarray | None, columns: np.ndarray | None = None) -> np.ndarray:
        """values[idx][:, columns] in one copy (none if both are the identity)."""
        if columns is not None and np.array_equal(columns, np.arange(values.shape[1])):
            columns = None
        if idx is None:
            return values if columns is None else values[:, columns]
        return values[idx] if columns is None else values[np.ix_(idx, columns)]

    grf = np.zeros((len(t_ns), 2, 2))
    for leg, side in enumerate(("left", "right")):
        idx, topic = aligned(f"grf/{side}")
        grf[:, leg, :] = pick(topic["force"], idx)
    idx, topic = aligned("gait_phase")
    stance = pick(topic["stance"], idx).astype(bool, copy=False)

    stimulation = activation = metabolic = None
    if "muscles" in topics and len(topics["muscles"]["t"]):
        idx, topic = aligned("muscles")
        mcols = _by_name(topic["names"], tuple(MUSCLE_NAMES), f"{ns}/muscles")
        activation = pick(topic["activation"], idx, mcols)
        metabolic = pick(topic["metabolic_power"], idx, mcols)
        if fields == "all":
            stimulation = pick(topic["stimulation"], idx, mcols)
            extra["muscle_force_n"] = pick(topic["force"], idx, mcols)
        del topic
    else:
        notes.append(f"no {ns}/muscles: muscle plots and metabolic cost skipped")

    # hip x: markers (≈ 30 Hz, the hip point) or status.distance (10 Hz)
    markers = topics.get("markers", _Topic(t=np.zeros(0, np.int64)))
    status = topics.get("status", _Topic(t=np.zeros(0, np.int64)))
    m_ns, s_ns = markers["t"], status["t"]
    if len(m_ns) >= 2:
        hip_x = _interpolate(m_ns * 1e-9, markers["x"], time_s)
        extra["hip_x_source"] = f"{ns}/markers (stick-figure hip point, {len(m_ns)} samples, PCHIP)"
    elif len(s_ns) >= 2:
        hip_x = _interpolate(s_ns * 1e-9, status["distance"], time_s)
        extra["hip_x_source"] = f"{ns}/status distance ({len(s_ns)} samples, PCHIP; x = travel since start)"
    else:
        raise BagDataError(
            f"bag {info.path} lacks {ns}/markers and {ns}/status: no forward hip position "
            "(needed for speed, stride length and cost of transport)"
        )

    commands = {}
    assist_topic = topics.get("assist_torque")
    if assist_topic is not None and len(assist_topic["t"]):
        sources = assist_topic["source"]
        for source in sorted(set(sources.tolist()), key=lambda x: sources.tolist().index(x)):
            rows = sources == source
            s_topic, _ = _clean(_select(assist_topic, rows))
            commands[source] = (s_topic["t"] * 1e-9, s_topic["torque"].reshape(-1, 6))
    assist = summed_assist_torque_nm(time_s, commands, assist_timeout_s)
    extra["assist_sources"] = sorted(commands)

    fell, cause, fall_time = False, "", math.nan
    if len(s_ns):
        fell, fall_time = bool(status["fallen"][-1]), float(status["fall_time"][-1])
        if "causes" in status:
            cause = status["causes"][-1]
        elif fell:
            last = status.get("last")
            cause = str(last.fall_cause) if last is not None and last.fallen else "unknown"

    custom = info.custom_data

    def custom_float(key: str, default: float) -> float:
        try:
            return float(custom[f"geyer_sim.{key}"])
        except (KeyError, ValueError):
            return default

    mass = body_mass_kg if body_mass_kg is not None else custom_float("body_mass_kg", DEFAULT_BODY_MASS_KG)
    extra["body_mass_source"] = (
        "given" if body_mass_kg is not None
        else "bag custom_data" if "geyer_sim.body_mass_kg" in custom
        else f"default {DEFAULT_BODY_MASS_KG:g} kg (Geyer & Herr 2010)"
    )
    if metabolic is not None:
        from .gait import _trapezoid

        extra["metabolic_energy_j"] = np.array(
            [_trapezoid(metabolic[:, i], time_s) for i in range(metabolic.shape[1])]
        )
    return GaitData(
        time_s=time_s,
        stance=stance,
        hip_x_m=hip_x,
        grf_n=grf,
        joint_angle_rad=pick(pos, None, cols),
        joint_velocity_rad_s=pick(vel, None, cols),
        assist_torque_nm=assist,
        stimulation=stimulation,
        activation=activation,
        metabolic_power_w=metabolic,
        body_mass_kg=mass,
        gravity_m_s2=custom_float("gravity_m_s2", GRAVITY_M_S2),
        fell=bool(fell),
        fall_cause=cause,
        fall_time_s=float(fall_time),
        integrator=custom.get("geyer_sim.integrator", ""),
        dt_s=custom_float("dt_s", math.nan),
        wall_time_s=custom_float("wall_time_s", math.nan),
        extra=extra,
        joint_muscle_torque_nm=pick(eff, None, cols),
    )


@dataclass
class StickFrame:
    """One markers message: stick-figure segments, GRF arrows and ground, m (world x, y)."""

    time_s: float
    segments: np.ndarray  # (k, 2, 2) [segment, end, (x, y)]
    arrows: list[np.ndarray]  # per foot in contact: (2, 2) tail, head
    ground: np.ndarray  # (m, 2) polyline


def read_stick_frames(
    bag: str | os.PathLike[str],
    *,
    namespace: str | None = None,
    start_s: float | None = None,
    end_s: float | None = None,
) -> list[StickFrame]:
    """The ``markers`` messages (stamp order) between start_s and end_s (sim time)."""
    info = bag_info(bag)
    ns = find_namespace(info, namespace)
    require_topics(info, ns, ("markers",))
    frames: list[StickFrame] = []
    for _topic, _log, msg in iter_decoded(info.path, [f"{ns}/markers"]):
        segments = ground = None
        t = math.nan
        arrows_list = []
        for m in msg.markers:
            pts = np.array([[p.x, p.y] for p in m.points], dtype=float).reshape(-1, 2)
            t = _ns(m.header.stamp) * 1e-9
            kind, action = int(m.type), int(m.action)
            if kind == 5 and len(pts) >= 2:  # LINE_LIST: the body
                segments = pts[: len(pts) // 2 * 2].reshape(-1, 2, 2)
            elif kind == 0 and action == 0 and len(pts) == 2:  # ARROW: GRF
                arrows_list.append(pts)
            elif kind == 4:  # LINE_STRIP: ground
                ground = pts
        if segments is None:
            continue
        if (start_s is not None and t < start_s - 1e-9) or (end_s is not None and t > end_s + 1e-9):
            continue
        frames.append(StickFrame(t, segments, arrows_list, ground if ground is not None else np.zeros((0, 2))))
    frames.sort(key=lambda f: f.time_s)
    return frames
