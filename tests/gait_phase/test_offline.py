"""exo-pantoe-detect over a CSV and over an MCAP bag: same events as the core, clear errors."""

from __future__ import annotations

import csv
import itertools
import math

import pytest

from exo_pantoe_control.gait_phase import cli
from exo_pantoe_control.gait_phase.detector import DetectorInput
from exo_pantoe_control.gait_phase.pairing import TickPairer
from exo_pantoe_control.gait_phase.params import DetectorParams

from . import synthetic as syn
from .bagmaker import via_stamp, write_bag


def _csv_cell(x: float) -> str:
    return "" if math.isnan(x) else repr(x)


def write_csv(path, samples: list[DetectorInput], columns: tuple[str, ...]) -> None:
    fields = {
        "heel_n": "heel",
        "forefoot_n": "forefoot",
        "toe_n": "toe",
        "vertical_load_n": "vertical_load",
        "ankle_angle_rad": "ankle_angle",
    }
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", *columns])
        for s in samples:
            w.writerow([repr(s.time), *(_csv_cell(getattr(s, fields[c])) for c in columns)])


def read_events(path) -> list[tuple[float, str, int]]:
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    return [(float(r["time_s"]), r["event"], int(r["stride"])) for r in rows]


def core_events(samples, **kw) -> list[tuple[float, str, int]]:
    events, _ = cli.detect(samples, DetectorParams(**kw))
    return [(round(e.time, 6), e.event.name, e.stride) for e in events]


@pytest.mark.parametrize(
    ("columns", "sensor_set"),
    [
        (("heel_n", "forefoot_n", "toe_n", "ankle_angle_rad"), "fsr3"),
        (("vertical_load_n", "ankle_angle_rad"), "load_cell"),
    ],
)
def test_csv_gives_the_core_events(tmp_path, columns, sensor_set, capsys):
    walk = syn.walk(strides=5, noise_bw=0.01, body_mass=80.0)
    src = tmp_path / "in.csv"
    write_csv(src, walk.samples, columns)
    out = tmp_path / "ev.csv"
    assert cli.main([str(src), "--body-mass", "80", "-o", str(out)]) == 0
    got = read_events(out)
    assert out.read_text().splitlines()[0] == "time_s,event,stride"
    # the core on the same samples, with the same NaN for the columns the CSV lacks
    want = core_events(
        [
            DetectorInput(
                time=s.time,
                tick=s.tick,
                heel=s.heel if "heel_n" in columns else math.nan,
                forefoot=s.forefoot if "forefoot_n" in columns else math.nan,
                toe=s.toe if "toe_n" in columns else math.nan,
                vertical_load=s.vertical_load if "vertical_load_n" in columns else math.nan,
                ankle_angle=s.ankle_angle,
            )
            for s in walk.samples
        ],
        body_mass=80.0,
        sensor_set=sensor_set,
    )
    assert [(round(t, 6), e, k) for t, e, k in got] == want
    assert {e for _, e, _ in got} == {"HS", "FF", "MS", "HO", "TO"}
    assert f"sensor set {sensor_set}" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("time_s,heel_n,forefoot_n\n0.0,1.0,abc\n", "column forefoot_n: 'abc' is not a number"),
        ("time_s,heel_n,wobble_n\n0.0,1,2\n", "unknown column 'wobble_n'"),
        ("heel_n,forefoot_n\n1,2\n", "no time_s column"),
        ("time_s,toe_n\n0.0,1.0\n", "needs heel_n and forefoot_n"),
        ("time_s,heel_n,forefoot_n\n0.0,1.0\n", ":2: 2 cells, the header has 3"),
    ],
)
def test_csv_errors_name_the_column_without_traceback(tmp_path, capsys, text, needle):
    src = tmp_path / "bad.csv"
    src.write_text(text)
    assert cli.main([str(src)]) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert "Traceback" not in err


def test_bad_body_mass_is_refused_naming_the_range(tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("time_s,heel_n,forefoot_n\n0.0,0,0\n")
    assert cli.main([str(src), "--body-mass", "2"]) == 2
    assert "body_mass: 2.0 is outside the allowed range [20, 250]" in capsys.readouterr().err


def test_bag_gives_the_core_events_of_the_paired_samples(tmp_path):
    walk = syn.walk(strides=4, noise_bw=0.01)
    samples = via_stamp(walk.samples)
    bag = tmp_path / "bag"
    write_bag(bag, samples)
    out = tmp_path / "ev.csv"
    assert cli.main([str(bag), "-o", str(out), "--body-mass", "70"]) == 0
    got = [(round(t, 6), e, k) for t, e, k in read_events(out)]
    assert got == core_events(samples, body_mass=70.0)
    assert len(got) >= 15


def test_bag_without_the_foot_topic_is_named(tmp_path, capsys):
    assert cli.main([str(tmp_path / "nope")]) == 2
    assert "no such file or directory" in capsys.readouterr().err


def test_pairer_waits_for_both_streams_and_drops_incomplete_ticks():
    p = TickPairer(("foot", "ankle"))
    assert p.foot(0, 0.0, (1.0, 2.0, 3.0, 6.0)) is None
    s = p.joint("ankle", 0, 0.1)
    assert s is not None
    assert (s.tick, s.heel, s.ankle_angle) == (0, 1.0, 0.1)
    assert p.joint("ankle", 1, 0.2) is None  # tick 1 never gets its foot sample
    assert p.foot(2, 0.002, (1.0, 2.0, 3.0, 6.0)) is None
    assert p.joint("ankle", 2, 0.3) is not None
    assert p.dropped == 1
    assert p.foot(1, 0.001, (0.0, 0.0, 0.0, 0.0)) is None  # too late
    assert p.late == 1
    assert p.joint("toe", 3, 0.0) is None  # not a paired stream here


def test_params_file_and_detail_columns(tmp_path):
    walk = syn.walk(strides=3, noise_bw=0.01)
    src = tmp_path / "in.csv"
    write_csv(src, walk.samples, ("heel_n", "forefoot_n", "toe_n"))
    yaml_file = tmp_path / "p.yaml"
    yaml_file.write_text(
        "gait_phase_detector:\n  ros__parameters:\n    clock: lockstep\n    body_mass: 70.0\n"
        "    contact_on_bw: 0.06\n"
    )
    out = tmp_path / "ev.csv"
    assert cli.main([str(src), "--params", str(yaml_file), "--detail", "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "time_s,event,stride,detected_time_s,fallback"
    rows = [line.split(",") for line in lines[1:]]
    assert all(float(r[3]) >= float(r[0]) for r in rows)
    want = core_events(walk.samples, body_mass=70.0, contact_on_bw=0.06)
    assert [(round(float(r[0]), 6), r[1], int(r[2])) for r in rows] == want


def test_params_file_with_a_bad_value_is_refused(tmp_path, capsys):
    src = tmp_path / "in.csv"
    src.write_text("time_s,heel_n,forefoot_n\n0.0,0,0\n")
    yaml_file = tmp_path / "p.yaml"
    yaml_file.write_text("gait_phase_detector:\n  ros__parameters:\n    heel_off_bw: 0.9\n")
    assert cli.main([str(src), "--params", str(yaml_file)]) == 2
    assert "heel_off_bw: 0.9 is outside the allowed range" in capsys.readouterr().err


def test_truncated_bag_names_the_repair_command(tmp_path, capsys):
    """A recorder killed mid-write leaves no MCAP footer: the detector says what energy and
    info say, with the command that recovers the bag."""
    import shutil
    from pathlib import Path

    ref = Path(__file__).resolve().parents[2] / "bags" / "reference" / "active_toe_seed1"
    bag = tmp_path / "cut"
    shutil.copytree(ref, bag)
    (mcap,) = bag.glob("*.mcap")
    with mcap.open("r+b") as f:
        f.truncate(mcap.stat().st_size // 2)
    assert cli.main([str(bag)]) == 2
    err = capsys.readouterr().err
    assert f"run `exo-pantoe-bag repair {bag}`" in err and "Traceback" not in err


def test_score_compares_the_events_with_the_bags_true_ones(tmp_path, capsys):
    from exo_pantoe_control.gait_phase.events import Event
    from exo_pantoe_control.gait_phase.offline import read_truth_events
    from exo_pantoe_control.orchestration import scenario as scen
    from exo_pantoe_control.orchestration.fast import run_fast

    bag = tmp_path / "b"
    assert run_fast(scen.load("active_toe").with_overrides(strides=3, seed=1), bag).failure == ""
    truth = read_truth_events(bag)
    order = [Event.HS, Event.FF, Event.MS, Event.HO, Event.TO]
    assert [e for e, _ in truth[:10]] == order * 2
    assert all(b > a for (_, a), (_, b) in itertools.pairwise(truth))
    assert cli.main([str(bag), "--score", "-o", str(tmp_path / "events.csv")]) == 0
    out = capsys.readouterr().out
    rows = {r[0].strip(): r for r in (ln.split("|") for ln in out.splitlines()) if len(r) == 8}
    assert set(rows) >= {"HS", "FF", "MS", "HO", "TO"}
    heel = rows["HS"]
    assert int(heel[1]) == sum(e == Event.HS for e, _ in truth) >= 3
    # none false, and only the walk's first heel strike (t = 0, before any sample) missed
    assert int(heel[2]) == 1 and int(heel[3]) == 0
    assert float(heel[4]) < 50.0  # the attributed time within 50 ms of the truth


def test_score_on_an_older_bag_uses_the_event_ticks_stamps(capsys):
    from pathlib import Path

    from exo_pantoe_control.gait_phase.offline import read_truth_events

    bag = Path(__file__).resolve().parents[2] / "bags" / "reference" / "active_toe_seed1"
    truth = read_truth_events(bag)  # recorded before event_time existed
    assert len(truth) >= 10 and all(math.isfinite(t) for _, t in truth)
    assert cli.main([str(bag), "--score", "-o", "/dev/null"]) == 0
    assert "stamp median ms" in capsys.readouterr().out


def test_score_needs_a_bag(tmp_path, capsys):
    path = tmp_path / "s.csv"
    path.write_text("time_s,heel_force,forefoot_force,toe_force\n0.0,1,1,1\n")
    assert cli.main([str(path), "--score"]) == 2
    assert "--score needs a bag" in capsys.readouterr().err
