"""What ``shockmix run`` shows while it works: a one-time line when numba compiles kernels
(it listens to numba's ``numba:compile`` event, which fires only on a cache miss, so the
line is honest: none when every kernel comes from the on-disk cache), and a live progress
display (rich) of simulated time against ``t_end``, step, dt and its trend, rejected steps,
anomalies so far, wall time and ETA."""

from __future__ import annotations

import time

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.text import Text

#: refresh the display at most this often [s]
REFRESH = 0.1
#: dt trend over this many accepted steps
TREND_STEPS = 50


CACHED_NOTICE = "compiling kernels (once per installation; cached for later runs) ..."
PER_RUN_NOTICE = "compiling per-run kernels (numba does not cache them: compiled again in every process) ..."


class CompileNotice:
    """Context in which numba's compilations are counted and timed. The first compilation of
    a kernel that numba caches on disk prints, once, :data:`CACHED_NOTICE`; the first of a
    kernel it does not cache (a plugin's ``njit`` without ``cache=True``, compiled again in
    every process) prints :data:`PER_RUN_NOTICE`. :attr:`kernels` and :attr:`seconds`
    count the former, :attr:`per_run` and :attr:`per_run_seconds` the latter; only outermost
    compilations count (what numba compiles inside one is part of it)."""

    def __init__(self, console: Console, show: bool = True):
        self.console, self.show = console, show
        self.kernels, self.seconds, self.per_run, self.per_run_seconds = 0, 0.0, 0, 0.0
        self._open = []  # (start, cached) of the compilations in progress, outermost first

    def __enter__(self):
        from numba.core import event
        from numba.core.caching import NullCache

        notice = self

        class Listener(event.Listener):
            def on_start(self, ev):
                cached = not isinstance(getattr(ev.data["dispatcher"], "_cache", None), NullCache)
                if not notice._open:  # outermost: what it compiles inside (numba's own helpers) is part of it
                    if notice.show and (notice.kernels if cached else notice.per_run) == 0:
                        notice.console.print(CACHED_NOTICE if cached else PER_RUN_NOTICE, soft_wrap=True)
                    if cached:
                        notice.kernels += 1
                    else:
                        notice.per_run += 1
                notice._open.append((time.perf_counter(), cached))

            def on_end(self, ev):
                start, cached = notice._open.pop()
                if not notice._open:
                    if cached:
                        notice.seconds += time.perf_counter() - start
                    else:
                        notice.per_run_seconds += time.perf_counter() - start

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc):
        from numba.core import event

        event.unregister("numba:compile", self._listener)
        return False

    def lines(self) -> list[str]:
        out = [f"compiled {self.kernels} kernels in {self.seconds:.1f} s (cached for later runs)"] if self.kernels else []
        if self.per_run:
            out.append(f"compiled {self.per_run} per-run kernels in {self.per_run_seconds:.1f} s (numba does not cache them)")
        return out


def anomaly_count(d) -> int:
    """The anomalies of the latest accepted step (:mod:`shockmix.anomalies`), all kinds."""
    return int(np.maximum(d.anomalies[-1], 0).sum()) if d.anomalies else 0


class _Display(Progress):
    """A progress bar line, then a line of step details (:attr:`details`)."""

    details = ""

    def get_renderables(self):
        yield self.make_tasks_table(self.tasks)
        yield Text(self.details, overflow="ellipsis", no_wrap=True)


class RunProgress:
    """Observer of :func:`shockmix.driver.execute` that keeps a rich progress display:
    ``t = ... / t_end s  [bar]  percent  elapsed  ETA`` and below it the step, dt with its
    trend over the last :data:`TREND_STEPS` steps, rejected steps and anomalies so far."""

    def __init__(self, sim, console: Console):
        self.sim, self.console = sim, console
        self.anomalies = 0
        self._shown = 0.0
        self.progress = _Display(
            TextColumn("t = {task.description} / " + f"{sim.t_end:.4g} s"),
            BarColumn(bar_width=24),
            TextColumn("{task.percentage:>5.1f} %"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            refresh_per_second=1.0 / REFRESH,
        )
        self.task = self.progress.add_task(f"{sim.t:.4e}", total=sim.t_end, completed=sim.t)
        self._refresh()

    def _refresh(self) -> None:
        sim, d = self.sim, self.sim.diagnostics
        dt = d.dt
        trend = ""
        if len(dt) > TREND_STEPS:
            ratio = dt[-1] / dt[-1 - TREND_STEPS]
            trend = f" ({'falling' if ratio < 0.98 else 'rising' if ratio > 1.02 else 'steady'}: x{ratio:.3g} in {TREND_STEPS} steps)"
        self.progress.details = (
            f"step {sim.n}  dt {dt[-1]:.3e} s{trend}  rejected {d.rejected}  anomalies {self.anomalies}" if dt else f"step {sim.n}"
        )
        self.progress.update(self.task, completed=sim.t, description=f"{sim.t:.4e}")

    def __enter__(self):
        self.progress.start()
        return self

    def __exit__(self, *exc):
        self._refresh()
        self.progress.stop()
        return False

    def __call__(self, sim) -> None:
        self.anomalies += anomaly_count(sim.diagnostics)
        now = time.perf_counter()
        if now - self._shown >= REFRESH:
            self._shown = now
            self._refresh()
