"""What ``shockmix run`` shows while it works: a one-time line when numba compiles kernels
(it listens to numba's ``numba:compile`` event, which fires only on a cache miss, so the
line is honest: none when every kernel comes from the on-disk cache), and a live progress
display (rich) of simulated time against ``t_end``, step, dt and its trend, rejected steps,
anomalies so far, wall time and ETA."""

from __future__ import annotations

import time

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

#: refresh the display at most this often [s]
REFRESH = 0.1
#: dt trend over this many accepted steps
TREND_STEPS = 50


class CompileNotice:
    """Context in which a cache miss of a numba kernel prints, once, ``compiling kernels``;
    :attr:`seconds` is the wall time spent compiling (0 when every kernel was cached)."""

    def __init__(self, console: Console, show: bool = True):
        self.console, self.show = console, show
        self.seconds, self.kernels, self._depth, self._start = 0.0, 0, 0, 0.0

    def __enter__(self):
        from numba.core import event

        notice = self

        class Listener(event.Listener):
            def on_start(self, ev):
                if notice._depth == 0:
                    if notice.kernels == 0 and notice.show:
                        notice.console.print("compiling kernels (once per installation; cached for later runs) ...")
                    notice._start = time.perf_counter()
                notice._depth += 1
                notice.kernels += 1

            def on_end(self, ev):
                notice._depth -= 1
                if notice._depth == 0:
                    notice.seconds += time.perf_counter() - notice._start

        self._listener = Listener()
        event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc):
        from numba.core import event

        event.unregister("numba:compile", self._listener)
        return False


def anomaly_count(d) -> int:
    """Mixed cells of the latest accepted step whose closure did not converge or failed."""
    if not d.closure:
        return 0
    from .mixture import STAT_KEYS

    row = d.closure[-1]
    return int(row[STAT_KEYS.index("unconverged")] + row[STAT_KEYS.index("failed")])


class RunProgress:
    """Observer of :func:`shockmix.driver.execute` that keeps a rich progress display."""

    def __init__(self, sim, console: Console):
        self.sim, self.console = sim, console
        self.anomalies = 0
        self._shown = 0.0
        self.progress = Progress(
            TextColumn("t = {task.fields[t]} / {task.fields[t_end]} s"),
            BarColumn(),
            TextColumn("{task.percentage:>5.1f} %"),
            TextColumn("step {task.fields[step]}  dt {task.fields[dt]} {task.fields[trend]}  rejected {task.fields[rejected]}  anomalies {task.fields[anomalies]}"),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=console,
            transient=False,
            refresh_per_second=1.0 / REFRESH,
        )
        self.task = self.progress.add_task("run", total=sim.t_end, completed=sim.t, **self._fields())

    def _fields(self) -> dict:
        sim, d = self.sim, self.sim.diagnostics
        dt = d.dt
        trend = ""
        if len(dt) > TREND_STEPS:
            ratio = dt[-1] / dt[-1 - TREND_STEPS]
            trend = f"({'↓' if ratio < 0.98 else '↑' if ratio > 1.02 else '→'} x{ratio:.2f} / {TREND_STEPS} steps)"
        return dict(
            t=f"{sim.t:.4e}", t_end=f"{sim.t_end:.4e}", step=sim.n, dt=f"{dt[-1]:.3e}" if dt else "-", trend=trend,
            rejected=d.rejected, anomalies=self.anomalies,
        )

    def __enter__(self):
        self.progress.start()
        return self

    def __exit__(self, *exc):
        self.progress.update(self.task, completed=self.sim.t, **self._fields())
        self.progress.stop()
        return False

    def __call__(self, sim) -> None:
        self.anomalies += anomaly_count(sim.diagnostics)
        now = time.perf_counter()
        if now - self._shown >= REFRESH:
            self._shown = now
            self.progress.update(self.task, completed=sim.t, **self._fields())
