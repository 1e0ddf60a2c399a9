"""The passes of `python -m granular.io.progress watch` (package docstring): every `--interval`
seconds one line per running packing (packing_estimate, console_text) and the study's
(study_line), until run.sh is gone."""

import os
import sys
import time
from pathlib import Path

from granular.io.progress.console_text import packing_line
from granular.io.progress.logs import (
    FinishedLogs,
    attempt,
    ended,
    job_logs,
    launched,
    progress_records,
    read_lines,
    running_logs,
    thresholds,
)
from granular.io.progress.packing_estimate import estimate, history_of, packing_left
from granular.io.progress.study_line import StudyLine


class Watcher:
    """The passes of one `watch`: the finished logs' step counts (read once each), the most
    packings seen running at once, and the study's line."""

    def __init__(self, results, since):
        self.results, self.since = Path(results), since
        self.finished = FinishedLogs()
        self.first_seen = {}  # log path -> when a pass first saw it running
        self.slots = 1
        self.study = StudyLine(self.results, since, self.finished)

    def history(self, kind_logs):
        return history_of([runs for runs in map(self.finished.runs, kind_logs) if runs])

    def running(self, now):
        """[{kind, log, label, stage, what, wall, cpu, cpu_per_wall, left, how}] of the packings running
        now (wall and cpu: YADE's so far; before its first progress line, since the watcher saw the log)."""
        logs = job_logs(self.results)
        by_kind = {}
        for kind, _, log, _ in logs:
            by_kind.setdefault(kind, []).append(log)
        kind_of = {log: kind for kind, _, log, _ in logs}
        histories = {}  # kind -> history of its packings that ended ok (a running one has not)
        out = []
        for label, log, cfg in running_logs(self.results, self.since, now):
            lines = read_lines(log)
            if lines is None or ended(lines):
                continue
            kind = kind_of[log]
            mine = attempt(lines)
            records = progress_records(mine)
            eq, loading = thresholds(cfg)
            if kind not in histories:
                histories[kind] = self.history([p for p in by_kind[kind] if self.finished.ended_ok(p)])
            left, how = packing_left(records, eq, loading, histories[kind])
            last = records[-1] if records else {}
            self.first_seen.setdefault(log, now)
            wall = now - launched(lines, self.first_seen[log])  # the job's, from YADE's launch
            cpu = last.get("cpu", 0.0)
            est = estimate(mine, eq, loading)
            stage, what = est if est else ("starting", "no progress line yet")
            out.append(
                {
                    "kind": kind,
                    "log": log,
                    "label": label,
                    "stage": stage,
                    "what": what,
                    "wall": wall,
                    "cpu": cpu,
                    "cpu_per_wall": cpu / wall if cpu > 0 and wall > 0 else None,
                    "left": left,
                    "how": how,
                }
            )
        self.slots = max(self.slots, len(out))
        return out

    def study_line(self, running, now):
        """The study's line (study_line.StudyLine.line), or None without a plan of this run or once said."""
        return self.study.line(running, now, self.slots)

    def lines(self, now=None):
        """The lines of one pass: one per running packing, then the study's."""
        now = time.time() if now is None else now
        running = self.running(now)
        out = [packing_line(r, now) for r in running]
        study = self.study_line(running, now)
        return out + ([study] if study else [])


def report_lines(results, since, now=None):
    """The progress lines of one pass (package docstring), by a watcher that has seen no earlier pass."""
    return Watcher(results, since).lines(now)


def watch(results, interval, since, parent=None):
    """Print a pass every `interval` s; return once `parent` (run.sh's pid) is gone, so a killed
    run.sh leaves no watcher behind."""
    watcher = Watcher(results, since)
    while True:
        for line in watcher.lines():
            print(line, file=sys.stderr, flush=True)
        for _ in range(max(1, round(interval))):
            if parent is not None and os.getppid() != parent:
                return
            time.sleep(min(1.0, interval))
