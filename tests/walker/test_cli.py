from __future__ import annotations

import csv
from pathlib import Path

import pytest

from exo_pantoe_sim.walker.cli import main


def test_tiny_velocity_map_writes_csv_and_png(tmp_path: Path) -> None:
    rc = main(
        [
            "map",
            "velocity",
            "--lengths",
            "0.18:0.19:2",
            "--ratios",
            "0.3:0.32:2",
            "--map-rtol",
            "1e-8",
            "--processes",
            "2",
            "--out",
            str(tmp_path),
        ]
    )
    assert rc == 0
    for foot in ("rigid", "segmented"):
        rows = list(csv.DictReader((tmp_path / f"velocity_{foot}.csv").open()))
        assert len(rows) == 4
        assert all(r["note"] == "ok" for r in rows)
        assert all(0.1 < float(r["speed"]) < 1.0 for r in rows)
    png = tmp_path / "velocity_map.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_parameter_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["gait", "--foot-ratio", "-1"])
    assert rc == 2
    assert "foot_ratio" in capsys.readouterr().err


def test_bad_range_is_a_clear_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rc = main(["map", "velocity", "--lengths", "a:b", "--out", str(tmp_path)])
    assert rc == 2
    assert "start:stop:count" in capsys.readouterr().err
