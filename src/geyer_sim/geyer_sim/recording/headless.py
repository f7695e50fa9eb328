"""A headless run (``SimulationResult``) written as the rosbag2 bag the walker node would give.

    from geyer_sim.recording.headless import record_simulation
    record_simulation(result, "out/walk_bag", controller_source="time_profile")

``geyer-sim simulate --record DIR`` calls this after the run, so a headless walk and a ROS
walk recorded with ``ros2 bag record`` (or the project recorder) are read by one analysis
path (:mod:`geyer_sim.analysis.bag_data`).

Topics (namespace ``walker``; types, QoS, contents and stamps as in
:mod:`geyer_sim.nodes.walker_node`): ``joint_states``, ``grf/left``,
``grf/right``, ``gait_phase``, ``muscles`` and ``/clock`` (in that order) every recorded row (1 kHz by default), ``markers``
every ``round(rate / markers_rate_hz)`` rows (30 Hz → every 33 ms), ``status`` every
``round(rate / status_rate_hz)`` rows (10 Hz) plus a final one (as the node: at the end of
the duration, or the fallen state after a fall), and ``assist_torque`` (source = the
controller id) when a controller ran.

Mapping (kept in one place): each row goes through :func:`geyer_sim.nodes.tick_state.tick_state`
(ROS-free) with a small stand-in for the ``Simulation`` it normally reads, so the field values
are those the node publishes. The state at t = 0 (the node's first tick) is not a recorded row;
it is ``Simulation.state_row`` before the run (pass ``initial_row``) or rebuilt from the
parameters.

Times: every message's log time, publish time and ``header.stamp`` are simulation time (the
node stamps in sim time; a wall-clock ``ros2 bag record`` differs only in log times). An
AssistTorque answering the state at t_k is stamped t_k; its torque is the one the core applied
over [t_k, t_k + period), i.e. the ``R_ASSIST`` columns of the row at t_k + period (only the
controller's joints; the final tick has no answer). Headless-only differences: the status
``real_time_factor`` is the whole run's, ``assist_rejected``/``assist_clipped``/
``lockstep_misses`` are 0 (the headless safety wrapper clips before the core, no walker mixer).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..nodes.tick_state import (
    MARKER_ADD,
    MARKER_ARROW,
    MARKER_DELETE,
    MARKER_STYLES,
    TRUNK_JOINT_NAME,
    EventTracker,
    StrideSpeed,
    marker_geometry,
    terrain_of,
    tick_state,
)
from .bag_writer import BagWriter
from .qos import QosProfile

DEFAULT_NAMESPACE = "walker"
MARKERS_RATE_HZ = 30.0  # walker node defaults
STATUS_RATE_HZ = 10.0
ASSIST_TIMEOUT_S = 0.1
STATE_DEPTH = 1000  # what the walker node offers (geyer_sim.nodes.common.STATE_DEPTH)
STATE_QOS = QosProfile(history="keep_last", depth=STATE_DEPTH, reliability="reliable", durability="volatile")
LATEST_QOS = QosProfile(history="keep_last", depth=1, reliability="reliable", durability="volatile")
# visualization_msgs/Marker constants


def walker_topics(namespace: str = DEFAULT_NAMESPACE, assist: bool = False) -> dict[str, tuple[str, QosProfile]]:
    """Topic name → (type, offered QoS) of what the walker node (and a controller) publish."""
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    topics = {
        "/clock": ("rosgraph_msgs/msg/Clock", LATEST_QOS),
        f"{ns}/joint_states": ("sensor_msgs/msg/JointState", STATE_QOS),
        f"{ns}/grf/left": ("geometry_msgs/msg/WrenchStamped", STATE_QOS),
        f"{ns}/grf/right": ("geometry_msgs/msg/WrenchStamped", STATE_QOS),
        f"{ns}/gait_phase": ("geyer_msgs/msg/GaitPhase", STATE_QOS),
        f"{ns}/muscles": ("geyer_msgs/msg/MuscleStates", STATE_QOS),
        f"{ns}/status": ("geyer_msgs/msg/WalkerStatus", STATE_QOS),
        f"{ns}/markers": ("visualization_msgs/msg/MarkerArray", LATEST_QOS),
    }
    if assist:
        topics[f"{ns}/assist_torque"] = ("geyer_msgs/msg/AssistTorque", STATE_QOS)
    return topics


def stamp_of_ns(time_ns: int) -> dict[str, int]:
    sec, nanosec = divmod(int(time_ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


class _RowReplay:
    """Stand-in for ``Simulation`` in ``tick_state``: one recorded row and the run's events
    (``EventTracker`` counts only those up to the row's time)."""

    def __init__(self, events: Any) -> None:
        self.events = events
        self.state_row = np.zeros(0)
        self.time_s = 0.0

    def show(self, row: np.ndarray) -> None:
        self.state_row = row
        self.time_s = float(row[0])  # kernel.R_TIME


def marker_array(
    stamp: dict[str, int],
    points: dict[str, tuple[float, float]],
    grf_point_n: np.ndarray,
    terrain: tuple[int, float, float, float],
) -> dict[str, Any]:
    """The walker's MarkerArray as a dict: stick figure (id 0), GRF arrows (1, 2), ground (3)."""
    geometry = marker_geometry(points, grf_point_n, terrain)
    markers = []
    for style, xy in zip(MARKER_STYLES, geometry.points_per_marker(), strict=True):
        deleted = style.type == MARKER_ARROW and not xy  # an unloaded foot's arrow
        markers.append({
            "header": {"stamp": stamp, "frame_id": "world"}, "ns": "walker", "id": style.id,
            "type": style.type, "action": MARKER_DELETE if deleted else MARKER_ADD,
            "pose": {"orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
            "scale": dict(zip("xyz", style.scale, strict=True)),
            "color": dict(zip("rgba", style.rgba, strict=True)),
            "points": [{"x": float(x), "y": float(y), "z": 0.0} for x, y in xy],
        })
    return {"markers": markers}


def _status_message(
    stamp: dict[str, int], s: Any, stride: StrideSpeed, result: Any, rtf: float,
    fallen: bool, accepted: int, sources: list[str],
) -> dict[str, Any]:
    """WalkerStatus of tick state ``s`` (as ``walker_node.publish_status``)."""
    return {
        "header": {"stamp": stamp, "frame_id": ""}, "sim_time": s.time_s,
        "real_time_factor": rtf, "paused": False, "fallen": fallen,
        "fall_cause": result.fall_cause if fallen else "",
        "fall_time": float(result.fall_time_s) if fallen else math.nan,
        "distance": float(stride.distance(s.hip_x_m)),
        "speed": float(stride.speed(s.time_s, s.hip_x_m)),
        "assist_accepted": accepted, "assist_rejected": 0, "assist_clipped": 0,
        "lockstep_misses": 0, "active_sources": sources,
    }


@dataclass
class RecordStats:
    """What :func:`record_simulation` wrote and what it cost."""

    path: str
    message_counts: dict[str, int]
    wall_time_s: float
    cpu_time_s: float
    bytes_written: int


def record_simulation(
    result: Any,
    path: str | os.PathLike[str],
    *,
    initial_row: np.ndarray | None = None,
    controller_source: str | None = None,
    controller_joints: tuple[str, ...] | None = None,
    controller_period_s: float | None = None,
    namespace: str = DEFAULT_NAMESPACE,
    markers_rate_hz: float = MARKERS_RATE_HZ,
    status_rate_hz: float = STATUS_RATE_HZ,
    custom_data: dict[str, str] | None = None,
    compression: str = "zstd",
) -> RecordStats:
    """Write ``result`` as a rosbag2 MCAP bag at ``path`` (which must not exist).

    ``controller_source`` (AssistTorque.source, e.g. ``"time_profile"``) adds the
    ``assist_torque`` topic with ``controller_joints`` (default: the joints with any nonzero
    assistance, else all six) every ``controller_period_s`` (default: the row period).
    ``custom_data`` is added to metadata.yaml next to what the analysis reads back
    (body mass, parameters variant, integrator, dt, wall time; keys ``geyer_sim.*``).
    """
    from ..analysis.gait_data import body_mass_of
    from ..model import kernel
    from ..model.constants import build_constants
    from ..model.sensors import JOINT_NAMES, MUSCLE_NAMES
    from ..model.simulation import PHI_TO_JOINT, Simulation, body_points_of
    from ..model.state import NQ
    from ..nodes.tick_state import (
        StrideSpeed,
    )

    wall0, cpu0 = time.perf_counter(), time.process_time()
    rows = np.asarray(result.rows, dtype=float)
    if initial_row is None:
        initial_row = Simulation(result.params).state_row.copy()
    prepended = not (len(rows) and rows[0, kernel.R_TIME] <= initial_row[kernel.R_TIME])
    all_rows = np.vstack([initial_row[None, :], rows]) if prepended else rows
    period_s = float(np.median(np.diff(all_rows[:, kernel.R_TIME]))) if len(all_rows) > 1 else 1e-3
    rate_hz = 1.0 / period_s
    markers_every = max(1, round(rate_hz / markers_rate_hz))
    status_every = max(1, round(rate_hz / status_rate_hz))
    assist = controller_source is not None
    assist_every = max(1, round((controller_period_s or period_s) / period_s))
    device = getattr(result, "device", None)
    if assist:
        # the controller's answers: with a device its command (before the bus and the
        # actuator), without one the applied torque, which is the same
        answer_col = kernel.R_ASSIST if device is None else kernel.R_DEV_REQUEST
        applied = -rows[:, answer_col : answer_col + 6][:, PHI_TO_JOINT]
        if controller_joints is None:
            used = np.flatnonzero(np.any(applied != 0.0, axis=0))
            controller_joints = tuple(JOINT_NAMES[j] for j in used) or tuple(JOINT_NAMES)
        joint_index = [JOINT_NAMES.index(j) for j in controller_joints]
    constants = build_constants(result.params)
    terrain = terrain_of(result.params)
    rtf = float(result.duration_s / result.wall_time_s) if result.wall_time_s > 0 else math.nan

    meta = {
        "geyer_sim.source": "headless",
        "geyer_sim.body_mass_kg": f"{body_mass_of(result.params):.6g}",
        "geyer_sim.integrator": str(result.integrator),
        "geyer_sim.dt_s": f"{result.dt_s:.9g}",
        "geyer_sim.wall_time_s": f"{result.wall_time_s:.6g}",
        "geyer_sim.duration_s": f"{result.duration_s:.9g}",
        "geyer_sim.gravity_m_s2": f"{float(result.params['body.gravity_m_s2']):.6g}",
        **(custom_data or {}),
    }
    topics = walker_topics(namespace, assist)
    names = list(topics)
    t_clock, t_joints, t_grf_l, t_grf_r, t_gait, t_muscles, t_status, t_markers = names[:8]
    t_assist = names[8] if assist else None
    t_device = None
    if device is not None:  # DeviceState every row, as the walker node publishes it
        t_device = f"/{namespace.strip('/')}/device/state" if namespace.strip("/") else "/device/state"
        topics[t_device] = ("geyer_msgs/msg/DeviceState", STATE_QOS)
        device_joints = [j for j in JOINT_NAMES if j in device.actuators]
        device_index = np.array([JOINT_NAMES.index(j) for j in device_joints], dtype=np.intp)

    replay = _RowReplay(result.events)
    events = EventTracker()
    joint_names = [*JOINT_NAMES, TRUNK_JOINT_NAME]
    muscle_names = list(MUSCLE_NAMES)
    n_ticks = len(all_rows)
    writer = BagWriter(path, compression=compression, custom_data=meta, flush_period_s=None,
                       background_flush=False)
    try:
        for name, (type_name, qos) in topics.items():
            writer.add_topic(name, type_name, [qos])
        write = writer.write_message
        stride: StrideSpeed | None = None

        def sources(accepted: int) -> list[str]:
            return [controller_source] if assist and accepted else []

        accepted = 0
        for k in range(n_ticks):
            replay.show(all_rows[k])
            s = tick_state(replay, events)
            ns = s.time_ns
            stamp = stamp_of_ns(ns)
            last = k == n_ticks - 1
            fallen_tick = last and bool(result.fell)
            if stride is None:
                stride = StrideSpeed(s.time_s, s.hip_x_m)
            # publish_state
            write(t_joints, ns, {
                "header": {"stamp": stamp, "frame_id": ""}, "name": joint_names,
                "position": s.position_rad.tolist(), "velocity": s.velocity_rad_s.tolist(),
                "effort": s.effort_nm.tolist(),
            })
            grf = s.grf_n
            for leg, topic in enumerate((t_grf_l, t_grf_r)):
                write(topic, ns, {
                    "header": {"stamp": stamp, "frame_id": "world"},
                    "wrench": {"force": {"x": float(grf[leg, 0]), "y": float(grf[leg, 1]), "z": 0.0},
                               "torque": {"x": 0.0, "y": 0.0, "z": 0.0}},
                })
            stance = s.stance
            write(t_gait, ns, {
                "header": {"stamp": stamp, "frame_id": ""},
                "stance": [bool(stance[0]), bool(stance[1])],
                "stance_delayed": [bool(x) for x in s.stance_delayed],
                "double_support": bool(stance[0] and stance[1]),
                "heel_strike": [bool(x) for x in s.heel_strike],
                "toe_off": [bool(x) for x in s.toe_off],
                "last_heel_strike_time": [float(x) for x in s.last_heel_strike_s],
                "last_stride_duration": [float(x) for x in s.last_stride_duration_s],
                "stride_count": [int(x) for x in s.stride_count],
            })
            write(t_muscles, ns, {
                "header": {"stamp": stamp, "frame_id": ""}, "name": muscle_names,
                "stimulation": s.muscle_stimulation.tolist(),
                "activation": s.muscle_activation.tolist(),
                "fiber_length": s.muscle_fiber_length_m.tolist(),
                "fiber_velocity": s.muscle_fiber_velocity_m_s.tolist(),
                "force": s.muscle_force_n.tolist(),
                "metabolic_power": s.muscle_metabolic_power_w.tolist(),
            })
            if t_device is not None:
                i = device_index
                write(t_device, ns, {
                    "header": {"stamp": stamp, "frame_id": ""}, "joint_names": device_joints,
                    "commanded_torque": s.device_commanded_nm[i].tolist(),
                    "received_torque": s.device_received_nm[i].tolist(),
                    "actuator_torque": s.device_actuator_nm[i].tolist(),
                    "delivered_torque": s.device_delivered_nm[i].tolist(),
                    "actuator_angle": s.device_angle_rad[i].tolist(),
                    "actuator_velocity": s.device_velocity_rad_s[i].tolist(),
                    "interface_deflection": s.device_deflection_rad[i].tolist(),
                    "mechanical_power": (s.device_delivered_nm[i] * s.joint_velocity_rad_s[i]).tolist(),
                })
            write(t_clock, ns, {"clock": stamp})

            if fallen_tick:  # walker_node._on_fall: the fallen state, then its status
                write(t_status, ns, _status_message(
                    stamp, s, stride, result, rtf, True, accepted, sources(accepted)))
                break
            if k % markers_every == 0:
                q = all_rows[k, kernel.R_Q : kernel.R_Q + NQ]
                write(t_markers, ns, marker_array(stamp, body_points_of(q, constants), s.grf_point_n, terrain))
            stride.update(s.time_s, s.hip_x_m, s.heel_strike)
            if k % status_every == 0:
                write(t_status, ns, _status_message(
                    stamp, s, stride, result, rtf, False, accepted, sources(accepted)))
            if last:  # end of the duration: the node publishes the status once more
                write(t_status, ns, _status_message(
                    stamp, s, stride, result, rtf, False, accepted, sources(accepted)))
                break
            if assist and k % assist_every == 0:
                # answer to the state at t_k: the torque applied over [t_k, t_k + period),
                # recorded in the next row (rows[k] is all_rows[k + 1] when t = 0 was added)
                applied_row = applied[k if prepended else k + 1]
                write(t_assist, ns, {
                    "header": {"stamp": stamp, "frame_id": ""}, "source": controller_source,
                    "joint_names": list(controller_joints),
                    "torque": [float(applied_row[j]) for j in joint_index],
                })
                accepted += 1
        counts = writer.message_counts
    finally:
        writer.close()
    size = sum(p.stat().st_size for p in writer.path.iterdir() if p.is_file())
    return RecordStats(
        path=str(writer.path), message_counts=counts,
        wall_time_s=time.perf_counter() - wall0, cpu_time_s=time.process_time() - cpu0,
        bytes_written=size,
    )
