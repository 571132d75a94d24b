"""What must be matched before the HAL's tick 0: subscribers of its topics, and the
publishers the recorder has to see (a message sent earlier would be missing from the bag)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..common import topics
from ..recording.params import SPECS, topic_prefixes, wanted
from .scenario import Scenario, node_parameters


def recorded_publishers(scenario: Scenario, recorder_fixed: Mapping[str, Any]) -> dict[str, int]:
    """Publishers the recorder must have matched, per stack topic it records, before tick 0."""
    nodes = set(scenario.nodes)
    counts = {t: 1 for t in (*topics.SEA_STATE.values(), topics.FOOT_SENSORS)}
    counts[topics.GROUND_TRUTH] = counts[topics.JOINT_STATES] = 1
    if topics.GAIT_PHASE_DETECTOR in nodes:
        counts[topics.GAIT_PHASE] = 1
    for joint in topics.JOINTS:
        if topics.CONTROLLER_OF_JOINT[joint] in nodes:
            counts[topics.MOTOR_COMMAND[joint]] = counts[topics.CONTROLLER_STATE[joint]] = 1
    given = node_parameters(scenario, topics.RECORDER, recorder_fixed).get("topics")
    names = given if given is not None else next(s.default for s in SPECS if s.name == "topics")
    prefixes = topic_prefixes(names)
    return {t: n for t, n in counts.items() if wanted(t, prefixes)}


def expected_subscribers(scenario: Scenario, detector_pairs_toe: bool) -> dict[str, int]:
    """Subscribers each HAL topic must have before the HAL may publish tick 0."""
    nodes = set(scenario.nodes)
    counts: dict[str, int] = {}
    rec = 1 if topics.RECORDER in nodes else 0
    det = 1 if topics.GAIT_PHASE_DETECTOR in nodes else 0
    for joint in topics.JOINTS:
        ctrl = 1 if topics.CONTROLLER_OF_JOINT[joint] in nodes else 0
        reads = det if joint == "ankle" or detector_pairs_toe else 0
        counts[topics.SEA_STATE[joint]] = rec + reads + ctrl
    counts[topics.FOOT_SENSORS] = rec + det
    counts[topics.GROUND_TRUTH] = rec
    if det:
        ctrls = sum(1 for j in topics.JOINTS if topics.CONTROLLER_OF_JOINT[j] in nodes)
        counts[topics.GAIT_PHASE] = rec + ctrls
    return counts
