"""SIGTERM and SIGINT during training: finish the iteration, save, and pause the run.

A batch system's preemption (Slurm, Kubernetes), `timeout` and Ctrl-C all signal the trainer. Raised
as an exception at an arbitrary point (Python's default for SIGINT), the signal lands inside a graph
replay or a PPO update, and what was learned since the last `save_interval` checkpoint is lost. Here the
first SIGTERM or SIGINT only asks the runner to stop: at the end of the current iteration it saves
`model_<N>.pt`, marks the run "paused" and exits with status 0, exactly as when `time_budget_s` runs out,
so `resume=<run folder>` continues it. A second signal aborts at once (KeyboardInterrupt, the run marked
"interrupted"). In a Hydra multirun sweep (several trainings in one process) the sweep's later jobs do
not start once a stop signal came: :func:`refuse_after_stop` raises KeyboardInterrupt at their start.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT)
_received = ""  # the first stop signal this process got ("SIGTERM received"), for a sweep's later jobs


def refuse_after_stop(label: str) -> None:
    """Called as a training starts: KeyboardInterrupt if this process already got a stop signal (an
    earlier job of the same multirun sweep paused on it), so that one Ctrl-C ends the whole sweep."""
    if _received:
        raise KeyboardInterrupt(f"{_received} earlier in this process: {label} not started")


def reset() -> None:
    """Forget a stop signal received earlier (tests; a program that goes on training by design)."""
    global _received
    _received = ""


@contextlib.contextmanager
def pause_on_signals(runner, label: str) -> Iterator[None]:
    """While inside, SIGTERM / SIGINT set ``runner.stop_requested`` (checked at every iteration's end);
    a second one raises KeyboardInterrupt. Outside the main thread (where Python cannot install
    handlers) nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, _frame):
        global _received
        name = signal.Signals(signum).name
        if runner.stop_requested:
            raise KeyboardInterrupt(f"second stop signal ({name})")
        runner.stop_requested = _received = f"{name} received"
        print(f"{label} {name}: pausing at the end of this iteration (send it again to abort now)", flush=True)

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


__all__ = ["pause_on_signals", "refuse_after_stop", "reset", "STOP_SIGNALS"]
