"""Foot contact split and the foot-sole sensor model."""

from __future__ import annotations

import math
import statistics

import pytest

from exo_pantoe_sim.foot import (
    FOOT_LENGTH,
    FootSensorModel,
    FootSensorParams,
    contact_split,
)
from exo_pantoe_sim.gait_data import load_template
from exo_pantoe_sim.wearer import Wearer, WearerParams
from exo_pantoe_sim.wearer_errors import WearerParameterError


def test_contact_split_is_continuous_and_progresses_heel_to_toe() -> None:
    tpl = load_template()
    ff, ho, to = tpl.foot_flat, tpl.heel_off, tpl.toe_off
    grid = [i / 4000 for i in range(int(to * 4000))]
    cops = [contact_split(p, ff, ho, to)[0] for p in grid]
    assert cops == sorted(cops)  # the CoP only moves forward during stance
    assert 0.0 < cops[0] < 0.05 and 0.6 * FOOT_LENGTH < cops[-1] < FOOT_LENGTH
    for p in grid:
        _, h, f, t = contact_split(p, ff, ho, to)
        assert h + f + t == pytest.approx(1.0)
        assert min(h, f, t) >= 0.0
    eps = 1e-9
    for event in (ff, ho):
        left, right = contact_split(event - eps, ff, ho, to), contact_split(event, ff, ho, to)
        for a, b in zip(left, right, strict=True):
            assert a == pytest.approx(b, abs=1e-6)
    assert contact_split(ff - eps, ff, ho, to)[2] == 0.0  # forefoot unloaded before FF
    assert contact_split(ho, ff, ho, to)[1] == 0.0  # heel unloaded from HO
    swing = contact_split(0.8, ff, ho, to)
    assert math.isnan(swing[0]) and swing[1:] == (0.0, 0.0, 0.0)


def _readings(params: FootSensorParams, seed: int = 0, seconds: float = 3.0) -> list:
    w = Wearer(WearerParams(), seed=1)
    model = FootSensorModel(params, seed=seed)
    out = []
    for n in range(int(seconds * 1000)):
        s = w.state(n * 1e-3)
        out.append((s, model.measure(s)))
    return out


def test_fsr3_reads_each_region_with_offset_and_noise() -> None:
    rows = _readings(FootSensorParams())
    p = FootSensorParams()
    swing = [r for s, r in rows if s.vertical_grf == 0.0]
    assert statistics.mean(r.heel_force for r in swing) == pytest.approx(p.heel_offset_n, abs=0.5)
    assert statistics.mean(r.forefoot_force for r in swing) == pytest.approx(
        p.forefoot_offset_n, abs=0.5
    )
    assert statistics.stdev(r.toe_force for r in swing) == pytest.approx(p.fsr_noise_n, rel=0.15)
    for s, r in rows:
        assert r.vertical_load == pytest.approx(r.heel_force + r.forefoot_force + r.toe_force)
        assert abs(r.heel_force - s.heel_load - p.heel_offset_n) < 6 * p.fsr_noise_n


def test_noise_scale_scales_the_noise() -> None:
    rows = _readings(FootSensorParams(noise_scale=3.0))
    swing = [r.heel_force for s, r in rows if s.vertical_grf == 0.0]
    assert statistics.stdev(swing) == pytest.approx(9.0, rel=0.15)


def test_load_cell_set_gives_nan_fsrs() -> None:
    rows = _readings(FootSensorParams(sensor_set="load_cell"), seconds=1.0)
    for s, r in rows:
        assert math.isnan(r.heel_force) and math.isnan(r.forefoot_force)
        assert math.isnan(r.toe_force)
        assert r.vertical_load == pytest.approx(s.vertical_grf + 5.0, abs=12.0)
    both = _readings(FootSensorParams(sensor_set="fsr3+load_cell"), seconds=0.3)
    assert all(not math.isnan(r.heel_force) and not math.isnan(r.vertical_load) for _, r in both)


def test_saturation_clips_the_reading() -> None:
    rows = _readings(FootSensorParams(fsr_saturation_n=300.0, load_cell_saturation_n=500.0))
    assert max(r.heel_force for _, r in rows) == 300.0
    assert max(s.heel_load for s, _ in rows) > 500.0
    cell = FootSensorModel(
        FootSensorParams(sensor_set="load_cell", load_cell_saturation_n=500.0), 0
    )
    assert cell.measure_loads(600.0, 300.0, 0.0).vertical_load == 500.0


def test_sensor_noise_is_seeded() -> None:
    a = [r for _, r in _readings(FootSensorParams(), seed=4, seconds=0.5)]
    b = [r for _, r in _readings(FootSensorParams(), seed=4, seconds=0.5)]
    c = [r for _, r in _readings(FootSensorParams(), seed=5, seconds=0.5)]
    assert a == b and a != c


@pytest.mark.parametrize(
    ("mapping", "field"),
    [
        ({"sensor_set": "fsr2"}, "sensor_set"),
        ({"noise_scale": -1.0}, "noise_scale"),
        ({"fsr_saturation_n": 0.0}, "fsr_saturation_n"),
        ({"heel_offset_n": math.inf}, "heel_offset_n"),
        ({"fsr_noise_n": True}, "fsr_noise_n"),
        ({"nope": 1}, "nope"),
    ],
)
def test_bad_sensor_parameters_are_refused(mapping, field) -> None:
    with pytest.raises(WearerParameterError, match=field):
        FootSensorParams.from_mapping(mapping)
