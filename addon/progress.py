"""A bake's progress as a fraction done and the time it still needs (pure Python, no bpy: the tests
run it without Blender). update() is fed by the library's progress callback, on the solve thread;
readers use only the snapshot it replaces whole, so they never see half an update."""
import math
import time
from typing import List, NamedTuple, Optional, Tuple

# Points closer in time than this are not kept, and beyond _MOST_POINTS every other one is dropped:
# the fit's cost stays small however many shots a bake takes.
_MIN_SPACING_SECONDS = 0.1
_MOST_POINTS = 256
# The rate is fitted over this last part of the elapsed time: convergence slows as a bake goes on,
# so the early, fast shots would promise too early an end.
_RECENT_PART = 0.5


def fraction_done(library_fraction: float, residual: float, tolerance: float) -> float:
    """How far the residual has fallen from 1 towards the tolerance on a log scale, or the library's
    fraction (shots of max_shots, frames done per frame) when that is further; 0..1."""
    fraction = library_fraction
    if 0.0 < tolerance < 1.0:
        fraction = max(fraction, math.log(residual) / math.log(tolerance) if residual > 0.0 else 1.0)
    return min(1.0, max(0.0, fraction))


def _finish_time(points: List[Tuple[float, float]]) -> Optional[float]:
    """When the least-squares line through the recent (time, fraction) points reaches 1; None
    without two points or a positive rate."""
    if len(points) < 2:
        return None
    since = points[-1][0] - _RECENT_PART * (points[-1][0] - points[0][0])
    recent = [point for point in points[:-2] if point[0] >= since] + points[-2:]
    ts, fs = [t for t, _ in recent], [f for _, f in recent]
    t_mean, f_mean = sum(ts) / len(ts), sum(fs) / len(fs)
    spread = sum((t - t_mean) ** 2 for t in ts)
    rate = sum((t - t_mean) * (f - f_mean) for t, f in zip(ts, fs)) / spread if spread > 0.0 else 0.0
    if rate <= 0.0:
        return None
    return ts[-1] + (1.0 - fs[-1]) / rate


class Snapshot(NamedTuple):
    fraction: float
    shots: int
    residual: float
    finish_time: Optional[float]  # on the Progress clock; None: not known yet


def _percent(fraction: float) -> str:
    # Rounded down, so 100 % means done; the margin keeps 0.29 from reading 28 %.
    return "%d %%" % math.floor(100 * fraction + 1e-9)


def _count(number: int, noun: str) -> str:
    return "{:,} {}{}".format(number, noun, "" if number == 1 else "s")


def _time_left(seconds: Optional[float]) -> str:
    if seconds is None:
        return "time left \u2014"
    if seconds < 60:
        return "about %d s left" % round(seconds)
    minutes = round(seconds / 60)
    if minutes < 60:
        return "about %d min left" % minutes
    return "about %d h %d min left" % divmod(minutes, 60)


class Progress:
    """tolerance: the bake's (0: none, the library's fraction alone); clock: seconds, for the tests."""

    def __init__(self, tolerance: float, clock=time.monotonic):
        self.tolerance = tolerance
        self.clock = clock
        self.snapshot = Snapshot(0.0, 0, 1.0, None)
        self._points: List[Tuple[float, float]] = []  # (time, fraction)

    def update(self, library_fraction: float, shots: int, residual: float) -> None:
        now = self.clock()
        fraction = fraction_done(library_fraction, residual, self.tolerance)
        finish = self.snapshot.finish_time
        if not self._points or now - self._points[-1][0] >= _MIN_SPACING_SECONDS:
            self._points.append((now, fraction))
            if len(self._points) > _MOST_POINTS:
                self._points = self._points[(len(self._points) - 1) % 2::2]  # keeps the newest
            finish = _finish_time(self._points)
        self.snapshot = Snapshot(fraction, shots, residual, finish)

    def seconds_left(self, snapshot: Optional[Snapshot] = None) -> Optional[float]:
        """Counts down between updates (a shot may take seconds); never negative."""
        finish = (snapshot if snapshot is not None else self.snapshot).finish_time
        return None if finish is None else max(0.0, finish - self.clock())

    def status_parts(self) -> List[str]:
        """["63 %", "1,350 shots", "about 40 s left"]"""
        snapshot = self.snapshot
        return [_percent(snapshot.fraction), _count(snapshot.shots, "shot"), _time_left(self.seconds_left(snapshot))]

    def status_text(self) -> str:
        """For the status bar: 63 % · 1,350 shots · about 40 s left."""
        return " \u00b7 ".join(self.status_parts())

    def log_line(self, final: bool = False) -> str:
        """For a log: 63 % (1,350 shots, residual 3.1e-02), about 40 s left; final: without the time left."""
        snapshot = self.snapshot
        line = "%s (%s, residual %.1e)" % (_percent(snapshot.fraction), _count(snapshot.shots, "shot"),
                                           snapshot.residual)
        return line if final else line + ", " + _time_left(self.seconds_left(snapshot))
