"""Console progress for training: one line instead of rsl_rl's screen of text per iteration.

On a terminal it is a live rich progress bar; otherwise (CI, a log file, a subprocess) one plain line
every few iterations and at the end. Each line shows iteration / total, env steps per second, mean
episode reward, mean episode length, the ETA and, when given, the curriculum's current values
(`vx_mps 3.36`, `impulse_scale 0.24`, ...). rsl_rl keeps writing TensorBoard as usual.
"""

from __future__ import annotations

import datetime
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass
class IterationStats:
    iteration: int  # iterations completed so far (1-based)
    total: int  # the run's target
    steps_per_s: float
    mean_reward: float | None
    mean_episode_length: float | None
    eta_s: float
    extra: dict[str, float] = field(default_factory=dict)  # e.g. the curriculum's values


def _fmt_eta(seconds: float) -> str:
    return str(datetime.timedelta(seconds=int(max(0.0, seconds))))


def format_line(label: str, s: IterationStats) -> str:
    rew = "   n/a" if s.mean_reward is None else f"{s.mean_reward:8.3f}"
    length = "  n/a" if s.mean_episode_length is None else f"{s.mean_episode_length:7.1f}"
    width = len(str(s.total))
    extra = "".join(f"  {k} {v:.3g}" for k, v in s.extra.items())
    return (
        f"{label} it {s.iteration:>{width}}/{s.total}  {s.steps_per_s:>10,.0f} steps/s  "
        f"reward {rew}  ep len {length}  ETA {_fmt_eta(s.eta_s)}{extra}"
    )


class TrainingProgress:
    """Progress of one training run from iteration ``start`` to ``total``."""

    def __init__(self, label: str, start: int, total: int, *, enabled: bool = True, stream=None,
                 extra: Callable[[], dict[str, float]] | None = None) -> None:
        self.label = label
        self.extra = extra  # called once per shown line: values to append (the curriculum's)
        self.start = start
        self.total = total
        self.enabled = enabled
        self.stream = stream or sys.stdout
        self._t0 = time.monotonic()
        self._live = None
        self._task = None
        self._last = None
        self._every = max(1, (total - start) // 20)
        if enabled and getattr(self.stream, "isatty", lambda: False)():
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn

            self._live = Progress(
                TextColumn("[bold]{task.description}"),
                BarColumn(bar_width=30),
                TextColumn("{task.fields[line]}"),
                console=Console(file=self.stream),
                transient=False,
            )
            self._task = self._live.add_task(label, total=total - start, line=f"it {start}/{total}")
            self._live.start()

    def update(self, iteration: int, steps_per_s: float, mean_reward: float | None,
               mean_episode_length: float | None) -> IterationStats:
        done = iteration - self.start
        elapsed = time.monotonic() - self._t0
        eta = elapsed / max(done, 1) * (self.total - iteration)
        s = IterationStats(iteration, self.total, steps_per_s, mean_reward, mean_episode_length, eta,
                           dict(self.extra()) if self.extra is not None else {})
        self._last = s
        if not self.enabled:
            return s
        if self._live is not None:
            line = format_line("", s).strip()
            self._live.update(self._task, completed=done, line=line)
        elif done % self._every == 0 or iteration >= self.total or done == 1:
            print(format_line(self.label, s), file=self.stream, flush=True)
        return s

    def close(self) -> None:
        if self._live is not None:
            self._live.stop()
            self._live = None
        if self.enabled and self._last is not None:
            elapsed = time.monotonic() - self._t0
            done = self._last.iteration - self.start
            print(f"{self.label} {done} iteration{'s' if done != 1 else ''} in {_fmt_eta(elapsed)}",
                  file=self.stream, flush=True)
            self._last = None
