"""The multirun summary: a Hydra callback (conf/config.yaml) saying which jobs of a sweep failed."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

# --------------------------------------------------------------------------------------------------
# Multirun summary (a Hydra callback, configured in conf/config.yaml)
# --------------------------------------------------------------------------------------------------
try:
    from hydra.experimental.callback import Callback as _HydraCallback
except Exception:  # noqa: BLE001
    _HydraCallback = object  # type: ignore[misc,assignment]


class SweepSummary(_HydraCallback):  # type: ignore[misc]
    """Says, at the end of a multirun, which jobs finished and which failed (and where their run
    folders are); also writes ``summary.json`` into the sweep folder. Hydra goes on with the next job
    when one fails and exits non-zero at the end."""

    def __init__(self) -> None:
        self.jobs: list[dict] = []
        self.sweep_dir: str | None = None
        self._printed = False
        self._atexit = False
        self._multirun = False

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._multirun = True
        try:
            self.sweep_dir = str(config.hydra.sweep.dir)
        except Exception:  # noqa: BLE001
            self.sweep_dir = None
        if not self._atexit:
            import atexit

            atexit.register(self.report)  # Hydra raises before on_multirun_end when a job failed
            self._atexit = True

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        from hydra.core.utils import JobStatus

        if not self._multirun:
            return
        status = getattr(job_return, "status", None)
        ok = status == JobStatus.COMPLETED
        value = getattr(job_return, "_return_value", None)
        entry = {"overrides": list(getattr(job_return, "overrides", []) or []),
                 "status": "ok" if ok else "failed"}
        if ok:
            entry["run_dir"] = str(value) if value is not None else None
        else:
            entry["error"] = f"{type(value).__name__}: {str(value).strip().splitlines()[0] if str(value).strip() else ''}"
            entry["run_dir"] = getattr(value, "tailwarp_run_dir", None)
            print(f"job failed ({' '.join(entry['overrides'])}): {entry['error']}", file=sys.stderr, flush=True)
        self.jobs.append(entry)

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        self.report()

    def report(self) -> None:
        if self._printed or not self.jobs:
            return
        self._printed = True
        failed = [j for j in self.jobs if j["status"] != "ok"]
        lines = [f"multirun: {len(self.jobs) - len(failed)} of {len(self.jobs)} jobs finished, {len(failed)} failed"]
        for j in self.jobs:
            where = j.get("run_dir") or "-"
            extra = f"  {j['error']}" if j["status"] != "ok" else ""
            lines.append(f"  {'ok    ' if j['status'] == 'ok' else 'FAILED'} {' '.join(j['overrides'])}  -> {where}{extra}")
        print("\n".join(lines), file=sys.stderr if failed else sys.stdout, flush=True)
        if self.sweep_dir:
            try:
                import json

                from tailwarp.checkpoints import atomic_write_text

                Path(self.sweep_dir).mkdir(parents=True, exist_ok=True)
                atomic_write_text(Path(self.sweep_dir) / "summary.json", json.dumps(self.jobs, indent=2) + "\n")
            except OSError:
                pass


def format_exception_line(e: BaseException) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


