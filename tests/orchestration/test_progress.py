"""The run's progress bar: strides done and the real-time factor; quiet in logs."""

from __future__ import annotations

import io

from exo_pantoe_control.orchestration.progress import ProgressBar


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_render_shows_strides_and_real_time_factor() -> None:
    bar = ProgressBar(20, "active_toe", stream=io.StringIO())
    line = bar.render(5, 6.0, 4.0)
    assert line.startswith("active_toe [########......................] 5/20 strides")
    assert line.endswith("sim    6.00 s  RTF  1.50x")
    assert "RTF  0.00x" in bar.render(0, 0.0, 0.0)  # no wall time yet: no division


def test_a_log_gets_one_line_per_stride_a_terminal_a_redrawn_line() -> None:
    log = io.StringIO()
    bar = ProgressBar(3, "x", stream=log)
    for done, sim in ((0, 0.1), (0, 0.2), (1, 1.2), (1, 1.3), (2, 2.4)):
        bar.update(done, sim, 1.0)
    bar.close()
    assert [ln.split(" strides")[0][-3:] for ln in log.getvalue().splitlines()] == [
        "0/3",
        "1/3",
        "2/3",
    ]
    tty = _Tty()
    bar = ProgressBar(3, "x", stream=tty)
    bar.update(0, 0.1, 1.0)
    bar.update(0, 0.2, 1.0)
    bar.close()
    text = tty.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n")
