"""Batched MuJoCo worlds on mujoco_warp (see `batched_sim`)."""

from tailwarp.sim.batched_sim import BatchedSim, SimOptions, SimulationError, resolve_device

__all__ = ["BatchedSim", "SimOptions", "SimulationError", "resolve_device"]
