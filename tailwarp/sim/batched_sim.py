"""N MuJoCo worlds stepped by mujoco_warp, seen from torch without copies.

One `BatchedSim.step()` advances every world by `substeps` physics steps. The substeps are captured
once into a Warp graph (a CUDA graph on the GPU, a replayed command list on the CPU) and replayed,
so a control step costs one launch and no Python per substep. Controls, applied forces and the
state are exchanged through persistent torch views of the Warp arrays (`ctrl`, `xfrc_applied`,
`qpos`, ...): write them in place (`sim.ctrl.copy_(q_des)`), never rebind them, because the graph
keeps the pointers it was captured with.

This layer knows nothing about robots, tasks or RL.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import mujoco_warp as mjw
import torch
import warp as wp

# No per-module "load on device" lines (hundreds per process); TAILWARP_WARP_VERBOSE=1 shows them.
if not os.environ.get("TAILWARP_WARP_VERBOSE"):
    wp.config.quiet = True
    wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)


# Overflow bits that only say the solver stopped at its iteration cap: the state is still valid.
_SOFT_LIMITS = int(mjw.OverflowType.ITERATIONS | mjw.OverflowType.LS_ITERATIONS)


class SimulationError(RuntimeError):
    """Raised when the physics cannot go on (too many worlds went bad in one step)."""


def resolve_device(device: str) -> str:
    """`auto` → `cuda:0` when a CUDA device is present, else `cpu`; `cuda` → `cuda:0`."""
    if device == "auto":
        return "cuda:0" if torch.cuda.is_available() and wp.get_cuda_device_count() > 0 else "cpu"
    if device == "cuda":
        return "cuda:0"
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise SimulationError(f"device={device!r} was asked for but torch sees no CUDA device")
    return device


@dataclass(frozen=True)
class SimOptions:
    """What the batched simulation needs beyond the MjModel (all from `conf/sim`)."""

    substeps: int  # physics steps per control step (decimation)
    nconmax: int  # contacts per world (pooled over worlds by mujoco_warp)
    njmax: int  # constraint rows per world (a hard per-world limit)
    max_bad_fraction: float = 0.05  # more bad worlds than this in one step raises SimulationError
    max_abs_qvel: float = 1.0e3  # |qvel| above this marks a world as diverged


class BatchedSim:
    """`num_worlds` copies of `mjm` on `device`, with torch views of the state.

    Views (all float32, on `self.device`, leading dim N = num_worlds):
    `qpos [N, nq]`, `qvel [N, nv]`, `ctrl [N, nu]`, `actuator_force [N, nu]`,
    `xfrc_applied [N, nbody, 6]` (force(3), torque(3) in the world frame, at the body COM, as C MuJoCo),
    `geom_xpos [N, ngeom, 3]`, `geom_xmat [N, ngeom, 3, 3]`, `xpos [N, nbody, 3]`, `time [N]`.
    Contacts are one flat pool for all worlds: `contact_geom [C, 2]`, `contact_worldid [C]`,
    `contact_dist [C]`, of which the first `nacon[0]` are valid.
    """

    def __init__(self, mjm: mujoco.MjModel, num_worlds: int, device: str, options: SimOptions):
        self.mjm = mjm
        self.num_worlds = int(num_worlds)
        self.device = torch.device(resolve_device(device))
        self.options = options
        self._wp_device = wp.get_device(str(self.device))
        with wp.ScopedDevice(self._wp_device):
            self.m = mjw.put_model(mjm)
            if self._wp_device.is_cuda and not wp.is_conditional_graph_supported():
                self.m.opt.graph_conditional = False  # needs CUDA >= 12.4; fixed iteration count otherwise
            # reaching the solver's iteration caps is not an error (the step is still usable): no warning
            self.m.opt.warn_overflow = int(self.m.opt.warn_overflow) & ~_SOFT_LIMITS
            self.d = mjw.make_data(mjm, nworld=self.num_worlds, nconmax=options.nconmax, njmax=options.njmax)
        self._make_views()
        self._reset_mask = torch.zeros(self.num_worlds, dtype=torch.bool, device=self.device)
        self._reset_mask_wp = wp.from_torch(self._reset_mask)
        self._graph = None
        self._reset_graph = None

    # ------------------------------------------------------------------ views
    def _make_views(self) -> None:
        d = self.d
        self.qpos = wp.to_torch(d.qpos)
        self.qvel = wp.to_torch(d.qvel)
        self.ctrl = wp.to_torch(d.ctrl)
        self.actuator_force = wp.to_torch(d.actuator_force)
        self.xfrc_applied = wp.to_torch(d.xfrc_applied)
        self.xpos = wp.to_torch(d.xpos)
        self.geom_xpos = wp.to_torch(d.geom_xpos)
        self.geom_xmat = wp.to_torch(d.geom_xmat)
        self.subtree_com = wp.to_torch(d.subtree_com)
        self.time = wp.to_torch(d.time)
        self.qacc_warmstart = wp.to_torch(d.qacc_warmstart)
        self.overflow = wp.to_torch(d.overflow)
        self.nacon = wp.to_torch(d.nacon)
        self.contact_geom = wp.to_torch(d.contact.geom)
        self.contact_worldid = wp.to_torch(d.contact.worldid)
        self.contact_dist = wp.to_torch(d.contact.dist)
        self._contact_index = torch.arange(self.contact_worldid.shape[0], device=self.device)

    # ------------------------------------------------------------------ stepping
    def _substeps(self) -> None:
        for _ in range(self.options.substeps):
            mjw.step(self.m, self.d)

    def capture(self) -> None:
        """Compile the kernels (first call: ~40 s on a cold CPU cache) and capture the substeps."""
        with wp.ScopedDevice(self._wp_device):
            state = (self.qpos.clone(), self.qvel.clone(), self.qacc_warmstart.clone(), self.time.clone())
            mjw.step(self.m, self.d)  # warm-up outside the capture: loads/compiles every module
            self.qpos.copy_(state[0]); self.qvel.copy_(state[1])
            self.qacc_warmstart.copy_(state[2]); self.time.copy_(state[3])
            with wp.ScopedCapture(force_module_load=False) as cap:
                self._substeps()
            self._graph = cap.graph
            self._reset_mask.zero_()
            mjw.reset_data(self.m, self.d, reset=self._reset_mask_wp)  # compile outside the capture
            with wp.ScopedCapture(force_module_load=False) as cap:
                mjw.reset_data(self.m, self.d, reset=self._reset_mask_wp)
            self._reset_graph = cap.graph

    def step(self) -> None:
        """Advance every world by `substeps` physics steps (one graph launch)."""
        if self._graph is None:
            self.capture()
        with wp.ScopedDevice(self._wp_device):
            wp.capture_launch(self._graph)

    def forward(self) -> None:
        """Recompute derived quantities (kinematics, contacts, forces) from the current state."""
        with wp.ScopedDevice(self._wp_device):
            mjw.forward(self.m, self.d)

    # ------------------------------------------------------------------ resets
    def reset_worlds(self, mask: torch.Tensor, qpos: torch.Tensor, qvel: torch.Tensor) -> None:
        """Reset the worlds where `mask [N] bool` is set to (`qpos [N, nq]`, `qvel [N, nv]`).

        Rows of `qpos`/`qvel` where `mask` is False are ignored, and those worlds are not touched:
        their state stays bit-identical. No host synchronisation (masked writes, not indexing).
        mujoco_warp's `reset_data` clears time, controls, applied forces and the solver warm start
        of the masked worlds; derived quantities (xpos, contacts) are recomputed by the next step.
        """
        if self._graph is None:
            self.capture()
        self._reset_mask.copy_(mask)
        with wp.ScopedDevice(self._wp_device):
            wp.capture_launch(self._reset_graph)  # mujoco_warp's reset_data on the masked worlds
        m = mask[:, None]
        self.qpos.copy_(torch.where(m, qpos, self.qpos))
        self.qvel.copy_(torch.where(m, qvel, self.qvel))

    # ------------------------------------------------------------------ health
    def bad_worlds(self) -> torch.Tensor:
        """`[N] bool`: worlds with a non-finite or diverged state, or a contact/constraint overflow."""
        finite = torch.isfinite(self.qpos).all(dim=1) & torch.isfinite(self.qvel).all(dim=1)
        diverged = self.qvel.abs().amax(dim=1) > self.options.max_abs_qvel
        return ~finite | diverged | ((self.overflow & ~_SOFT_LIMITS) != 0)

    def check_bad_count(self, n_bad: int) -> None:
        """Raise `SimulationError` when `n_bad` (the most bad worlds seen in one step) exceeds
        `max_bad_fraction` of the worlds. The caller decides how often to read that number back."""
        if n_bad > self.options.max_bad_fraction * self.num_worlds:
            raise SimulationError(
                f"{n_bad} of {self.num_worlds} worlds diverged or overflowed in one step "
                f"(limit sim.max_bad_fraction={self.options.max_bad_fraction}): the timestep may be too "
                f"large for this robot, or nconmax={self.options.nconmax}/njmax={self.options.njmax} too small"
            )

    # ------------------------------------------------------------------ contacts
    def contact_pairs(self) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """The flat contact pool as `(geom1 [C], geom2 [C], worldid [C], valid [C] bool)`.

        `valid` marks the first `nacon` entries that are touching (dist <= 0); no host sync.
        """
        valid = (self._contact_index < self.nacon[0]) & (self.contact_dist <= 0.0)
        worldid = self.contact_worldid.clamp(0, self.num_worlds - 1)
        return self.contact_geom[:, 0], self.contact_geom[:, 1], worldid, valid

    def close(self) -> None:
        """Drop the graph and device arrays so their memory can be reused (multirun jobs)."""
        self._graph = None
        for name in list(vars(self)):
            if name not in ("mjm", "num_worlds", "device", "options"):
                setattr(self, name, None)
