"""ROS node base: lockstep answers to a fake walker (skipped without rclpy/geyer_msgs)."""

import math
import os

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")
geyer_msgs_msg = pytest.importorskip("geyer_msgs.msg")

from assist_controllers.lib.afo import AFOController
from assist_controllers.lib.time_profile import TimeProfileController
from assist_controllers.node_base import QOS, ControllerNode, _make_executor
from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from geyer_sim.model.sensors import JOINT_NAMES
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState


def stamp(t: float) -> Time:
    sec = math.floor(t)
    return Time(sec=sec, nanosec=round((t - sec) * 1e9))


class FakeWalker:
    def __init__(self, node, ns):
        self.node = node
        self.js = node.create_publisher(JointState, f"{ns}/walker/joint_states", QOS)
        self.gait = node.create_publisher(geyer_msgs_msg.GaitPhase, f"{ns}/walker/gait_phase", QOS)
        self.grf = [node.create_publisher(WrenchStamped, f"{ns}/walker/grf/{s}", QOS) for s in ("left", "right")]
        self.replies = []
        node.create_subscription(
            geyer_msgs_msg.AssistTorque, f"{ns}/walker/assist_torque", self.replies.append, QOS
        )

    def publish(self, t, hip_rad, heel_strike=(False, False)):
        g = geyer_msgs_msg.GaitPhase()
        g.header.stamp = stamp(t)
        g.stance = [True, True]
        g.heel_strike = list(heel_strike)
        self.gait.publish(g)
        for pub in self.grf:
            w = WrenchStamped()
            w.header.stamp = stamp(t)
            w.wrench.force.y = 400.0
            pub.publish(w)
        js = JointState()
        js.header.stamp = stamp(t)
        js.name = list(reversed(JOINT_NAMES))  # order must not matter
        pos = np.zeros(6)
        pos[0], pos[3] = hip_rad
        js.position = [float(x) for x in reversed(pos)]
        js.velocity = [0.0] * 6
        js.effort = [0.0] * 6
        self.js.publish(js)


@pytest.fixture
def ros():
    # Another module's probe may hold the default context already (it is per process).
    owner = not rclpy.ok()
    if owner:
        rclpy.init(args=[])
    yield
    if owner:
        rclpy.try_shutdown()


def lockstep(controller_cls, overrides, n_ticks, hip_of_t, heel_of_tick=lambda k: (False, False),
             before_tick=None):
    """Drive a controller node tick by tick; ``before_tick(k, driver, executor)`` runs first."""
    ns = f"/ctrl_test_{os.getpid()}"
    node = ControllerNode(controller_cls, namespace=ns, parameter_overrides=overrides)
    driver = rclpy.create_node("fake_walker", namespace=ns)
    walker = FakeWalker(driver, ns)
    executor = _make_executor()
    executor.add_node(node)
    executor.add_node(driver)
    try:
        for _ in range(200):  # discovery
            executor.spin_once(timeout_sec=0.01)
            if walker.js.get_subscription_count() and driver.count_publishers(f"{ns}/walker/assist_torque"):
                break
        for k in range(n_ticks):
            t = 1.0 + k * 1e-3
            if before_tick is not None:
                before_tick(k, driver, executor)
            walker.publish(t, hip_of_t(t), heel_of_tick(k))
            for _ in range(500):
                if len(walker.replies) > k:
                    break
                executor.spin_once(timeout_sec=0.01)
            assert len(walker.replies) == k + 1, f"no answer to tick {k}"
        return node, walker.replies
    finally:
        executor.shutdown()
        node.destroy_node()
        driver.destroy_node()


def test_afo_node_answers_every_tick_with_its_stamp(ros):
    overrides = [
        Parameter("learning_time_s", value=0.0),
        Parameter("ramp_time_s", value=0.0),
        Parameter("stiffness_nm_per_rad", value=20.0),
    ]
    hip = lambda t: (0.3 * math.sin(2 * math.pi * 0.9 * t), 0.1)
    node, replies = lockstep(AFOController, overrides, 300, hip)
    assert node.get_parameter("use_sim_time").value is True
    assert node.get_parameter("stiffness_nm_per_rad").value == 20.0
    for k, msg in enumerate(replies):
        assert msg.source == "afo"
        assert list(msg.joint_names) == ["left_hip", "right_hip"]
        assert msg.header.stamp == stamp(1.0 + k * 1e-3)
    assert np.isfinite([m.torque for m in replies]).all()
    assert max(abs(m.torque[0]) for m in replies) > 0.01  # it does command something
    assert node.safety.counters()["stale"] == 0


def test_time_profile_node_sees_latched_heel_strikes(ros):
    overrides = [Parameter("ramp_time_s", value=0.0), Parameter("n_strides", value=1)]
    # left heel strikes every 0.5 s "stride" (min stride 0.4 s): torque needs two strikes
    heel = lambda k: (k % 500 == 0, False)
    _node, replies = lockstep(TimeProfileController, overrides, 1300, lambda t: (0.0, 0.0), heel)
    left = np.array([m.torque[0] for m in replies])
    assert np.all(left[:500] == 0.0)
    assert left.min() == pytest.approx(-0.25 * 80.0, rel=1e-3)  # plantarflexion, negative
    assert np.argmin(left[500:1000]) == pytest.approx(252, abs=2)  # 50.4 % of 0.5 s


def set_parameters_through_service(driver, executor, node_name, ns, params):
    """``ros2 param set``'s path: the node's SetParameters service; the results."""
    from rcl_interfaces.srv import SetParameters

    client = driver.create_client(SetParameters, f"{ns}/{node_name}/set_parameters")
    for _ in range(500):
        if client.service_is_ready():
            break
        executor.spin_once(timeout_sec=0.01)
    request = SetParameters.Request(parameters=[p.to_parameter_msg() for p in params])
    future = client.call_async(request)
    for _ in range(500):
        if future.done():
            break
        executor.spin_once(timeout_sec=0.01)
    driver.destroy_client(client)
    return future.result().results


def test_live_tuning_changes_the_torque_from_the_next_tick_and_refuses_bad_values(ros):
    overrides = [Parameter("ramp_time_s", value=0.0), Parameter("n_strides", value=1)]
    heel = lambda k: (k % 500 == 0, False)
    hip = lambda t: (0.0, 0.0)
    ns = f"/ctrl_test_{os.getpid()}"
    results = {}

    def tune(k, driver, executor):
        if k == 700:  # mid-profile: a bad value, a fixed parameter, then a good value
            results["bad"] = set_parameters_through_service(
                driver, executor, "time_profile", ns, [Parameter("peak_torque_nm_per_kg", value=5.0)])
            results["fixed"] = set_parameters_through_service(
                driver, executor, "time_profile", ns, [Parameter("joint", value="hip_flexion")])
            results["unfit"] = set_parameters_through_service(  # onset before the stride starts
                driver, executor, "time_profile", ns, [Parameter("rise_time_fraction", value=0.6)])
        if k == 760:
            results["good"] = set_parameters_through_service(
                driver, executor, "time_profile", ns, [Parameter("peak_torque_nm_per_kg", value=0.5)])

    _node, reference = lockstep(TimeProfileController, overrides, 1000, hip, heel)
    node, tuned = lockstep(TimeProfileController, overrides, 1000, hip, heel, before_tick=tune)
    ref = np.array([m.torque[0] for m in reference])
    out = np.array([m.torque[0] for m in tuned])
    assert [r.successful for r in results["bad"]] == [False]
    assert "peak_torque_nm_per_kg" in results["bad"][0].reason
    assert [r.successful for r in results["fixed"]] == [False]
    assert [r.successful for r in results["unfit"]] == [False]
    assert "stride" in results["unfit"][0].reason
    assert [r.successful for r in results["good"]] == [True]
    # the refused values changed nothing; the good one doubles the profile from its tick on
    assert np.array_equal(out[:760], ref[:760])
    assert ref[760:800].min() < -1.0  # inside the profile
    np.testing.assert_allclose(out[760:], 2.0 * ref[760:], rtol=1e-12)
    assert node.get_parameter("peak_torque_nm_per_kg").value == 0.5
    assert node.get_parameter("rise_time_fraction").value == pytest.approx(0.233)


class _EventSpy:
    """Stands in for a node's /parameter_events publisher: keeps what the node publishes."""

    def __init__(self, publisher):
        self.publisher, self.events = publisher, []

    def publish(self, msg):
        self.events.append(msg)
        self.publisher.publish(msg)

    def __getattr__(self, name):
        return getattr(self.publisher, name)


class SpiedControllerNode(ControllerNode):
    def create_publisher(self, msg_type, topic, *args, **kwargs):
        pub = super().create_publisher(msg_type, topic, *args, **kwargs)
        if topic == "/parameter_events":  # rclpy's own, created first in Node.__init__
            self.parameter_events = _EventSpy(pub)
            return self.parameter_events
        return pub


@pytest.mark.parametrize("user_value", [None, False])
def test_use_sim_time_defaults_true_without_a_parameter_change(ros, user_value):
    """use_sim_time is declared true (or as the user set it), never changed after start: a
    change at start reached only the recorders that had discovered the node in time."""
    overrides = [] if user_value is None else [Parameter("use_sim_time", value=user_value)]
    node = SpiedControllerNode(TimeProfileController, namespace=f"/sim_time_test_{os.getpid()}",
                               parameter_overrides=overrides)
    try:
        events = node.parameter_events.events
        declared = {p.name: p.value.bool_value for e in events for p in e.new_parameters
                    if p.name == "use_sim_time"}
        assert declared == {"use_sim_time": user_value is None}
        assert node.get_parameter("use_sim_time").value is (user_value is None)
        assert [p.name for e in events for p in e.changed_parameters] == []
        assert node.get_clock().ros_time_is_active is (user_value is None)
    finally:
        node.destroy_node()
