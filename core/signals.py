"""SIGINT and SIGTERM while a run steps: the first signal asks the run to stop after the
step in progress (the driver then writes the state and raises :class:`KeyboardInterrupt`,
exit code 130 from the CLI); a second one interrupts at once."""

from __future__ import annotations

import contextlib
import signal
import threading

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopRequest:
    """Set by a stop signal; :meth:`check` raises :class:`KeyboardInterrupt` once set."""

    def __init__(self):
        self.signal: int | None = None

    def _handle(self, signum, frame):
        if self.signal is not None:
            raise KeyboardInterrupt(f"{signal.Signals(signum).name} (second signal)")
        self.signal = signum

    def check(self) -> None:
        """Raise :class:`KeyboardInterrupt` if a stop signal arrived."""
        if self.signal is not None:
            raise KeyboardInterrupt(signal.Signals(self.signal).name)


@contextlib.contextmanager
def stop_between_steps():
    """Context in which SIGINT and SIGTERM set a :class:`StopRequest` (yielded) instead of
    interrupting; the previous handlers are restored on exit. Outside the main thread,
    where Python cannot handle signals, the request is never set."""
    request = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield request
        return
    previous = {sig: signal.signal(sig, request._handle) for sig in STOP_SIGNALS}
    try:
        yield request
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
