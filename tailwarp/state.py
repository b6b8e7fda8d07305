"""Derived robot quantities, computed once per control step and read by every term.

Frames (documented once here, used everywhere):
- `*_w`: world frame (z up). `*_b`: trunk (body) frame, x forward, y left, z up.
- `base_lin_vel_w` is the free joint's linear velocity (world frame); `base_lin_vel_b = Rᵀ v`.
- `base_ang_vel_b` is the free joint's angular velocity, which MuJoCo stores in the body frame.
- `body_x_w`, `body_z_w`: the trunk's x and z axes expressed in the world frame (the paper's φ_x, φ_z).
- `joint_pos`, `joint_vel`, `torque`: actuated joints in actuator order (legs then arm).
- `foot_pos_w`, `foot_contact`, `nonfoot_contact`: from the last physics substep's kinematics and
  collision (one substep before the end of the control step; MuJoCo computes them before integrating).
"""

from __future__ import annotations

import torch

from tailwarp.math3d import quat_to_matrix


class RobotState:
    """Torch tensors `[N, ...]` describing every world's robot after a step (see module doc)."""

    def __init__(self, sim, robot, device: torch.device):
        self.sim = sim
        n = sim.num_worlds
        self.num_worlds = n
        self.qpos_adr = torch.tensor(robot.qpos_adr, dtype=torch.long, device=device)
        self.dof_adr = torch.tensor(robot.dof_adr, dtype=torch.long, device=device)
        self.foot_geom_ids = torch.tensor(robot.foot_geom_ids, dtype=torch.long, device=device)
        # geom id → foot index (0..3) or −1; the floor's id marks ground contacts.
        foot_of_geom = torch.full((robot.mjm.ngeom,), -1, dtype=torch.long, device=device)
        foot_of_geom[self.foot_geom_ids] = torch.arange(4, device=device)
        self._foot_of_geom = foot_of_geom
        self._floor = int(robot.floor_geom_id)
        self._foot_hits = torch.zeros(n * 4, device=device)
        self._nonfoot_hits = torch.zeros(n, device=device)
        self.update()

    def update(self) -> None:
        """Recompute every derived quantity from the simulator's views (no host sync)."""
        sim = self.sim
        qpos, qvel = sim.qpos, sim.qvel
        self.base_pos_w = qpos[:, 0:3]
        self.base_quat_w = qpos[:, 3:7]
        self.rot = quat_to_matrix(self.base_quat_w)
        self.body_x_w = self.rot[:, :, 0]
        self.body_z_w = self.rot[:, :, 2]
        self.base_lin_vel_w = qvel[:, 0:3]
        self.base_lin_vel_b = torch.einsum("nji,nj->ni", self.rot, self.base_lin_vel_w)
        self.base_ang_vel_b = qvel[:, 3:6]
        self.base_yaw = torch.atan2(self.rot[:, 1, 0], self.rot[:, 0, 0])
        self.tilt_rad = torch.acos(self.rot[:, 2, 2].clamp(-1.0, 1.0))  # angle(body z, world z)
        self.joint_pos = qpos[:, self.qpos_adr]
        self.joint_vel = qvel[:, self.dof_adr]
        self.torque = sim.actuator_force
        self.foot_pos_w = sim.geom_xpos[:, self.foot_geom_ids]
        self._update_contacts()

    def _update_contacts(self) -> None:
        g1, g2, world, valid = self.sim.contact_pairs()
        with_floor = valid & ((g1 == self._floor) | (g2 == self._floor))
        other = torch.where(g1 == self._floor, g2, g1)
        foot = self._foot_of_geom[other]
        is_foot = with_floor & (foot >= 0)
        self._foot_hits.zero_()
        self._foot_hits.scatter_add_(0, world * 4 + foot.clamp_min(0), is_foot.float())
        self._nonfoot_hits.zero_()
        self._nonfoot_hits.scatter_add_(0, world, (with_floor & (foot < 0)).float())
        self.foot_contact = self._foot_hits.view(-1, 4) > 0
        self.nonfoot_contact = self._nonfoot_hits > 0

    def snapshot(self) -> dict[str, torch.Tensor]:
        """Copies of the quantities evaluation reads (taken before auto-reset overwrites a world)."""
        keys = ("base_pos_w", "base_yaw", "body_z_w", "tilt_rad", "foot_contact", "nonfoot_contact", "base_lin_vel_w")
        return {k: getattr(self, k).clone() for k in keys}
