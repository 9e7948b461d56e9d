"""addon/progress.py, the bake's fraction done and time left: pure Python, run without Blender."""

import importlib.util

import pytest

import blender_run

_spec = importlib.util.spec_from_file_location("progress", blender_run.REPO / "addon" / "progress.py")
progress = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(progress)


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def tracked(tolerance, points):
    """A Progress fed (seconds, library fraction, shots, residual) points on a test clock."""
    clock = Clock()
    tracker = progress.Progress(tolerance, clock=clock)
    for seconds, fraction, shots, residual in points:
        clock.now = seconds
        tracker.update(fraction, shots, residual)
    return tracker, clock


@pytest.mark.parametrize("residual, expected", [
    (1.0, 0.0), (0.1, 0.5), (0.01, 1.0), (1e-3, 1.0), (2.0, 0.0), (0.0, 1.0)])
def test_fraction_is_the_residual_s_way_from_1_to_the_tolerance_on_a_log_scale(residual, expected):
    assert progress.fraction_done(0.0, residual, 0.01) == pytest.approx(expected)


def test_fraction_is_the_library_s_without_a_tolerance_or_when_further():
    assert progress.fraction_done(0.7, 1.0, 0.0) == pytest.approx(0.7)  # max_shots alone
    assert progress.fraction_done(0.7, 0.1, 0.01) == pytest.approx(0.7)  # max_shots reached first
    assert progress.fraction_done(0.2, 0.1, 0.01) == pytest.approx(0.5)


def test_constant_rate_gives_the_time_to_the_end_and_counts_down():
    tolerance = 0.01  # fraction 0.1 a second: residual tolerance ** (0.1 t)
    tracker, clock = tracked(tolerance, [(t, 0.0, 10 * t, tolerance ** (0.1 * t)) for t in range(1, 6)])
    assert tracker.snapshot.fraction == pytest.approx(0.5)
    assert tracker.seconds_left() == pytest.approx(5.0)
    clock.now += 2.0  # a long shot: no update, the estimate still runs down
    assert tracker.seconds_left() == pytest.approx(3.0)


def test_a_long_constant_rate_bake_keeps_its_estimate():
    """Thousands of shots: points are thinned, the rate stays right."""
    points = [(0.01 * i, 1e-4 * i, i, 1.0) for i in range(1, 5001)]  # 1 % a second, by shots
    tracker, _ = tracked(0.0, points)
    assert tracker.seconds_left() == pytest.approx(50.0)


def test_one_point_gives_no_estimate():
    tracker, _ = tracked(0.01, [(3.0, 0.0, 1, 0.5)])
    assert tracker.seconds_left() is None
    assert tracker.status_text() == "15 % \u00b7 1 shot \u00b7 time left \u2014"


def test_time_left_is_never_negative():
    tracker, clock = tracked(0.0, [(0.0, 0.5, 50, 0.2), (1.0, 0.6, 60, 0.1)])
    clock.now = 100.0  # long past the estimated end
    assert tracker.seconds_left() == 0.0
    stalled, _ = tracked(0.0, [(0.0, 0.6, 60, 0.1), (1.0, 0.5, 61, 0.2)])
    assert stalled.seconds_left() is None  # falling progress promises no end


def test_texts_say_percent_shots_residual_and_time_left():
    tracker, _ = tracked(0.0, [(0.0, 0.56, 1000, 0.04), (3.0, 0.59, 1350, 0.031)])
    assert tracker.log_line() == "59 % (1,350 shots, residual 3.1e-02), about 41 s left"
    assert tracker.log_line(final=True) == "59 % (1,350 shots, residual 3.1e-02)"
    assert tracker.status_text() == "59 % \u00b7 1,350 shots \u00b7 about 41 s left"
    slow, _ = tracked(0.0, [(0.0, 0.0, 1, 1.0), (60.0, 0.01, 2, 1.0)])
    assert slow.status_text().endswith("about 1 h 39 min left")
