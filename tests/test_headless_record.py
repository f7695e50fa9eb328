"""`simulate --record`: a headless run written as the walker node's bag (3 s, time_profile)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from geyer_sim.model import kernel
from geyer_sim.model.sensors import JOINT_NAMES, MUSCLE_NAMES
from geyer_sim.model.simulation import Simulation
from geyer_sim.recording import read_messages
from geyer_sim.recording.headless import record_simulation

DURATION_S = 3.0
NS = "/walker"
STATE_TOPICS = ("/clock", f"{NS}/joint_states", f"{NS}/grf/left", f"{NS}/grf/right",
                f"{NS}/gait_phase", f"{NS}/muscles")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """(result, bag path, record stats) of a 3 s walk with the time_profile controller."""
    from assist_controllers.lib import as_assist_hook, get_controller_class

    controller = get_controller_class("time_profile")({})
    hook = as_assist_hook(controller)
    sim = Simulation()
    initial = sim.state_row.copy()
    result = sim.run(DURATION_S, assist=hook, control_period_s=controller.control_period_s)
    bag = tmp_path_factory.mktemp("rec") / "walk_bag"
    stats = record_simulation(
        result, bag, initial_row=initial, controller_source=controller.source_id,
        controller_joints=controller.joint_names, controller_period_s=controller.control_period_s,
    )
    return result, bag, stats


def expected_counts() -> dict[str, int]:
    ticks = round(DURATION_S * 1000) + 1  # t = 0 … 3 s at 1 kHz, as the node publishes
    counts = dict.fromkeys(STATE_TOPICS, ticks)
    counts[f"{NS}/markers"] = len(range(0, ticks, 33))  # every round(1000 / 30) ticks
    counts[f"{NS}/status"] = len(range(0, ticks, 100)) + 1  # 10 Hz + the final one
    counts[f"{NS}/assist_torque"] = ticks - 1  # no answer to the last tick
    return counts


def test_counts_and_rates(run):
    _, bag, stats = run
    counts = expected_counts()
    assert stats.message_counts == counts
    for topic in STATE_TOPICS:  # 1 kHz within 1 %
        assert counts[topic] / DURATION_S == pytest.approx(1000.0, rel=0.01)
    assert counts[f"{NS}/markers"] / DURATION_S == pytest.approx(30.0, rel=0.02)
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert {t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]} == counts
    assert info["custom_data"]["geyer_sim.source"] == "headless"


def test_qos_like_the_node(run):
    _, bag, _ = run
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
           for t in info["topics_with_message_count"]}
    for topic, depth in ((f"{NS}/joint_states", 1000), (f"{NS}/status", 1000), (f"{NS}/assist_torque", 1000),
                         ("/clock", 1), (f"{NS}/markers", 1)):
        assert (qos[topic]["reliability"], qos[topic]["history"], qos[topic]["depth"],
                qos[topic]["durability"]) == ("reliable", "keep_last", depth, "volatile")


def test_rosbags_anyreader_values(run):
    from rosbags.highlevel import AnyReader

    result, bag, _ = run
    rows = result.rows
    angles = result.joint_angle_rad
    grf = result.grf_n
    counts: dict[str, int] = {}
    with AnyReader([bag]) as reader:  # types from the bag's own schemas
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types[f"{NS}/gait_phase"] == "geyer_msgs/msg/GaitPhase"
        assert types[f"{NS}/assist_torque"] == "geyer_msgs/msg/AssistTorque"
        for conn, log_ns, raw in reader.messages():
            k = counts.get(conn.topic, 0)
            counts[conn.topic] = k + 1
            if conn.topic not in (f"{NS}/joint_states", f"{NS}/grf/right", f"{NS}/status") or k % 7:
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            assert log_ns == stamp_ns
            if conn.topic == f"{NS}/status":
                assert msg.sim_time == pytest.approx(stamp_ns * 1e-9) and not msg.fallen
                continue
            assert stamp_ns == k * 1_000_000
            if k == 0:
                continue  # the t = 0 state is not a recorded row
            assert rows[k - 1, kernel.R_TIME] == pytest.approx(k * 1e-3)
            if conn.topic == f"{NS}/joint_states":
                assert list(msg.name) == [*JOINT_NAMES, "trunk_pitch"]
                np.testing.assert_array_equal(msg.position[:6], angles[k - 1])
                np.testing.assert_array_equal(msg.effort[:6], result.joint_muscle_torque_nm[k - 1])
            else:
                assert (msg.wrench.force.x, msg.wrench.force.y) == (grf[k - 1, 1, 0], grf[k - 1, 1, 1])
    assert counts == expected_counts()


def test_read_messages_values(run):
    result, bag, _ = run
    rows = result.rows
    gait, muscles, assist = [], [], []
    for m in read_messages(bag, topics=[f"{NS}/gait_phase", f"{NS}/muscles", f"{NS}/assist_torque"],
                           decode=True):
        {"gait_phase": gait, "muscles": muscles, "assist_torque": assist}[m.topic.split("/")[-1]].append(m.message)
    stance = np.array([g.stance for g in gait[1:]])
    np.testing.assert_array_equal(stance, result.stance)
    strikes = np.flatnonzero([g.heel_strike[0] for g in gait])
    np.testing.assert_allclose(strikes * 1e-3, result.events.heel_strike_s[0], atol=1e-9)
    assert gait[-1].stride_count[0] == len(result.events.heel_strike_s[0])
    assert list(muscles[0].name) == list(MUSCLE_NAMES)
    np.testing.assert_array_equal(
        np.array([m.metabolic_power for m in muscles[1:]]), rows[:, kernel.R_MET : kernel.R_MET + 14]
    )
    # AssistTorque stamped t_k carries the torque applied over [t_k, t_k + 1 ms) = row at t_k + 1 ms
    assert {a.source for a in assist} == {"time_profile"}
    assert list(assist[0].joint_names) == ["left_ankle", "right_ankle"]
    torque = np.array([a.torque for a in assist])
    np.testing.assert_array_equal(torque, result.assist_torque_nm[:, [2, 5]])


def test_refuses_existing_bag(run, tmp_path):
    from geyer_sim import cli

    result, bag, _ = run
    with pytest.raises(FileExistsError):
        record_simulation(result, bag)
    existing = tmp_path / "bag"
    existing.mkdir()
    assert cli.main(["simulate", "--duration", "0.1", "--record", str(existing), "--no-progress"]) == 2
    assert list(existing.iterdir()) == []


def test_cli_record(tmp_path, capsys):
    from geyer_sim import cli

    bag = tmp_path / "cli_bag"
    assert cli.main(["simulate", "--duration", "0.5", "--record", str(bag), "--no-progress"]) == 0
    assert "bag: " in capsys.readouterr().out
    topics = {m.topic for m in read_messages(bag)}
    assert f"{NS}/assist_torque" not in topics and f"{NS}/markers" in topics
    assert sorted(p.name for p in bag.iterdir()) == ["cli_bag_0.mcap", "metadata.yaml"]


def test_recorder_cost(run):
    """The writer's CPU cost per simulated second, printed for the record (not a limit)."""
    _, _, stats = run
    per_sim_s = stats.cpu_time_s / DURATION_S
    print(f"headless recorder: {stats.cpu_time_s:.2f} s CPU for {DURATION_S:g} s simulated "
          f"({per_sim_s * 1e3:.0f} ms per simulated s), {stats.bytes_written / 1e6:.1f} MB")
    assert per_sim_s < 5.0


@pytest.mark.ros
def test_headless_bags_offer_the_walker_nodes_state_qos():
    """Headless bags describe the same offered QoS as the walker node's publishers."""
    from geyer_sim.nodes import common
    from geyer_sim.recording import headless

    assert headless.STATE_DEPTH == common.STATE_DEPTH == common.STATE_QOS.depth


def test_streamed_bag_equals_the_bag_of_the_finished_run(run, tmp_path):
    """``simulate --record`` writes the bag while walking (``Simulation.run(on_rows=...)``);
    it holds the messages ``record_simulation`` writes from the finished run, byte for byte,
    but for the status ``real_time_factor`` (the run's so far vs the whole run's)."""
    import math

    from geyer_sim import cli

    _, bag, _ = run
    streamed = tmp_path / "streamed"
    assert cli.main(["simulate", "--duration", str(DURATION_S), "--controller", "time_profile",
                     "--record", str(streamed), "--no-progress"]) == 0

    def messages(path):
        out = {}
        for m in read_messages(path, decode=True):
            if m.topic.endswith("/status"):
                fields = {f: getattr(m.message, f) for f in m.message.__slots__ if f not in ("real_time_factor", "header")}
                value = {k: "nan" if isinstance(v, float) and math.isnan(v) else v for k, v in fields.items()}
            else:
                value = bytes(m.data)
            out.setdefault(m.topic, []).append((m.timestamp_ns, value))
        return out

    mine, theirs = messages(streamed), messages(bag)
    assert mine.keys() == theirs.keys()
    for topic in mine:
        assert mine[topic] == theirs[topic], topic
