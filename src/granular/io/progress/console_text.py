"""How the console progress reads: a time, a CPU amount, the clock, and a running packing's line."""

import time


def duration(seconds, unit=""):
    """A time for the console: '45 s', '2.5 min', '12 min', '2.4 h' (unit "CPU-": '45 CPU-s', …)."""
    if seconds < 90:
        return f"{seconds:.0f} {unit}s"
    if seconds < 10 * 60:
        return f"{seconds / 60:.1f} {unit}min"
    if seconds < 90 * 60:
        return f"{seconds / 60:.0f} {unit}min"
    return f"{seconds / 3600:.1f} {unit}h"


def cpu_amount(seconds):
    return duration(seconds, "CPU-")


def clock(now):
    return time.strftime("%H:%M:%S", time.localtime(now))


def packing_line(r, now):
    """The line of a running packing r (watcher.Watcher.running's dicts)."""
    return f"[progress {clock(now)}] {r['label']}: {r['stage']}, {r['what']}, {r['wall'] / 60:.1f} min, " + (
        f"~{duration(r['left'])} left ({r['how']})" if r["left"] is not None else f"time left: {r['how']}"
    )
