"""The recorder executable over DDS: lifecycle, a known stream, SIGINT and SIGKILL + repair."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
RECORDER = ROOT / "install/exo_pantoe_control/lib/exo_pantoe_control/recorder"
N = 1500

pytestmark = pytest.mark.ros


@pytest.fixture
def ros() -> Iterator[object]:
    import rclpy
    from rclpy.node import Node

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node("recorder_test_driver", context=ctx)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    yield node, executor
    node.destroy_node()
    executor.shutdown()
    rclpy.shutdown(context=ctx)


def _start(tmp: Path, chunk: int) -> subprocess.Popen:
    prov = yaml.safe_dump({"scenario": {"name": "node_test"}, "seed": 5, "git_commit": "t"})
    params = {
        "recorder": {
            "ros__parameters": {
                "output_dir": str(tmp),
                "bag_name": "bag",
                "chunk_size": chunk,
                "clock": "lockstep",
                "provenance": prov,  # a YAML text: the orchestrator passes it the same way
                "discovery_period": 0.1,
            }
        }
    }
    (tmp / "params.yaml").write_text(yaml.safe_dump(params))
    return subprocess.Popen(
        [str(RECORDER), "--ros-args", "--params-file", str(tmp / "params.yaml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )


def _publish_stream(node, executor, proc: subprocess.Popen) -> list:
    from exo_pantoe_control.common.qos import RECORDER_QOS as STATE_QOS  # no publisher-side drops
    from exo_pantoe_control.orchestration.lifecycle_client import LifecycleClient
    from exo_pantoe_msgs.msg import GaitPhase, SeaState

    pubs = {
        "/exo/ankle/sea_state": node.create_publisher(SeaState, "/exo/ankle/sea_state", STATE_QOS),
        "/exo/gait_phase": node.create_publisher(GaitPhase, "/exo/gait_phase", STATE_QOS),
        "/unrecorded": node.create_publisher(GaitPhase, "/unrecorded", STATE_QOS),
    }
    client = LifecycleClient(node, lambda t: executor.spin_once(timeout_sec=t))
    client.wait_ready("recorder", 15.0, lambda: proc.poll() is None)
    client.transition("recorder", "configure")
    client.transition("recorder", "activate")
    deadline = time.monotonic() + 10.0
    while any(p.get_subscription_count() == 0 for t, p in pubs.items() if t != "/unrecorded"):
        assert time.monotonic() < deadline, "the recorder did not subscribe"
        executor.spin_once(timeout_sec=0.05)
    for i in range(N):
        s = SeaState(seq=i, tick=i, bus_voltage=24.0, bus_current=0.001 * i)
        s.header.stamp.sec, s.header.stamp.nanosec = i // 1000, (i % 1000) * 1_000_000
        s.header.frame_id = "ankle"
        pubs["/exo/ankle/sea_state"].publish(s)
        g = GaitPhase(seq=i, tick=i, phase=i % 6)
        g.header.stamp = s.header.stamp
        pubs["/exo/gait_phase"].publish(g)
        pubs["/unrecorded"].publish(g)
        if i % 100 == 0:
            time.sleep(0.01)  # keep within the publishers' history depth
    for p in pubs.values():
        p.wait_for_all_acked()
    return list(pubs)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_gives_complete_bag(tmp_path: Path, ros, sig: signal.Signals) -> None:
    from exo_pantoe_control.recording import Bag, decode, layout_of

    node, executor = ros
    proc = _start(tmp_path, 1024 * 1024)
    try:
        _publish_stream(node, executor, proc)
        time.sleep(0.3)
        os.killpg(proc.pid, sig)
        out, _ = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, out.decode()
    bag = tmp_path / "bag"
    with Bag(bag) as b:
        assert set(b.topics) == {"/exo/ankle/sea_state", "/exo/gait_phase"}
        sea = decode(b.raw("/exo/ankle/sea_state"), layout_of(b.definition("/exo/ankle/sea_state")))
        assert list(sea["seq"]) == list(range(N))
        assert list(sea["log_time"]) == [i * 1_000_000 for i in range(N)]  # header stamps
        assert b.provenance["scenario"] == {"name": "node_test"}
        assert b.provenance["parameters"]["recorder"]["chunk_size"] == 1024 * 1024
    loss = yaml.safe_load((bag / "loss.yaml").read_text())
    assert loss["lost_total"] == 0
    assert loss["topics"]["/exo/gait_phase"]["received"] == N
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == 2 * N
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:  # a tool that knows nothing of this project
        seqs = [
            getattr(reader.deserialize(raw, c.msgtype), "seq")  # noqa: B009 - typed object
            for c, _t, raw in reader.messages()
            if c.topic == "/exo/gait_phase"
        ]
    assert seqs == list(range(N))


def test_sigkill_then_repair(tmp_path: Path, ros) -> None:
    from exo_pantoe_control.recording import Bag, TruncatedBagError, decode, layout_of
    from exo_pantoe_control.recording.cli import main as bag_cli

    node, executor = ros
    proc = _start(tmp_path, 4096)
    try:
        _publish_stream(node, executor, proc)
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    bag = tmp_path / "bag"
    crashed = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    names = {t["topic_metadata"]["name"] for t in crashed["topics_with_message_count"]}
    assert names == {"/exo/ankle/sea_state", "/exo/gait_phase"}  # kept current while recording
    with pytest.raises(TruncatedBagError):
        Bag(bag)
    assert bag_cli(["repair", str(bag)]) == 0
    with Bag(bag) as b:
        sea = decode(b.raw("/exo/ankle/sea_state"), layout_of(b.definition("/exo/ankle/sea_state")))
    # Every complete chunk kept: a contiguous prefix, short by at most one 4 KiB chunk.
    assert list(sea["seq"]) == list(range(sea.size))
    assert sea.size >= N - 4096 // 100


def test_matched_publishers_service(tmp_path: Path, ros) -> None:
    """What a launcher waits on before the first message: publishers matched per topic."""
    import json

    from std_srvs.srv import Trigger

    from exo_pantoe_control.common.qos import STATE_QOS
    from exo_pantoe_control.common.topics import RECORDER_MATCHED_SERVICE
    from exo_pantoe_control.orchestration.lifecycle_client import LifecycleClient
    from exo_pantoe_msgs.msg import GaitPhase

    node, executor = ros
    proc = _start(tmp_path, 1024 * 1024)
    try:
        client = LifecycleClient(node, lambda t: executor.spin_once(timeout_sec=t))
        client.wait_ready("recorder", 15.0, lambda: proc.poll() is None)
        srv = node.create_client(Trigger, RECORDER_MATCHED_SERVICE)
        assert srv.wait_for_service(timeout_sec=10.0)

        def matched() -> dict[str, int]:
            future = srv.call_async(Trigger.Request())
            executor.spin_until_future_complete(future, timeout_sec=5.0)
            assert future.done()
            return dict(json.loads(future.result().message))

        assert matched() == {}  # unconfigured: nothing subscribed
        client.transition("recorder", "configure")
        client.transition("recorder", "activate")
        first = node.create_publisher(GaitPhase, "/exo/gait_phase", STATE_QOS)
        other = node.create_publisher(GaitPhase, "/unrecorded", STATE_QOS)
        deadline = time.monotonic() + 10.0
        while matched().get("/exo/gait_phase") != 1:
            assert time.monotonic() < deadline, matched()
            time.sleep(0.1)
        second = node.create_publisher(GaitPhase, "/exo/gait_phase", STATE_QOS)
        while matched().get("/exo/gait_phase") != 2:
            assert time.monotonic() < deadline, matched()
            time.sleep(0.1)
        assert "/unrecorded" not in matched()
        del first, other, second
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        proc.communicate(timeout=10)
