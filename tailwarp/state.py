"""Derived robot quantities, computed once per control step and read by every term.

Frames (documented once here, used everywhere):
- `*_w`: world frame (z up). `*_b`: trunk (body) frame, x forward, y left, z up.
- `base_lin_vel_w` is the free joint's linear velocity (world frame); `base_lin_vel_b = Rᵀ v`.
- `base_ang_vel_b` is the free joint's angular velocity, which MuJoCo stores in the body frame.
- `body_x_w`, `body_z_w`: the trunk's x and z axes expressed in the world frame (the paper's φ_x, φ_z).
- `joint_pos`, `joint_vel`, `torque`: actuated joints in actuator order (legs then arm).
- `foot_pos_w`, `foot_contact`, `nonfoot_contact`, `trunk_contact` (a geom of the trunk body itself on the floor:
  a narrower fall than `nonfoot_contact`, which also counts thighs, shanks and the arm), `com_pos_w` (the whole robot's centre of mass, MuJoCo's
  `subtree_com` of the trunk): from the last physics substep's kinematics and collision (one substep
  before the end of the control step; MuJoCo computes them before integrating).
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
        self._trunk_of_geom = torch.as_tensor(robot.mjm.geom_bodyid == robot.trunk_body_id, device=device)
        self._floor = int(robot.floor_geom_id)
        self._trunk = int(robot.trunk_body_id)
        self._derive = derive_state  # compile() swaps in the fused version
        self.update()

    def update(self) -> None:
        """Recompute every derived quantity from the simulator's views (no host sync)."""
        sim = self.sim
        qpos, qvel = sim.qpos, sim.qvel
        g1, g2, world, valid = sim.contact_pairs()
        (self.rot, self.base_lin_vel_b, self.base_yaw, self.tilt_rad, self.joint_pos, self.joint_vel,
         self.foot_pos_w, self.foot_contact, self.nonfoot_contact, self.trunk_contact) = self._derive(
            qpos, qvel, sim.geom_xpos, self.qpos_adr, self.dof_adr, self.foot_geom_ids,
            g1, g2, world, valid, self._foot_of_geom, self._trunk_of_geom, self._floor, self.num_worlds)
        self.base_pos_w = qpos[:, 0:3]
        self.base_quat_w = qpos[:, 3:7]
        self.body_x_w = self.rot[:, :, 0]
        self.body_z_w = self.rot[:, :, 2]
        self.base_lin_vel_w = qvel[:, 0:3]
        self.base_ang_vel_b = qvel[:, 3:6]
        self.torque = sim.actuator_force
        self.com_pos_w = sim.subtree_com[:, self._trunk]

    def compile(self) -> None:
        """Fuse `derive_state` with torch.compile (fewer kernels per update; compiles on first call)."""
        self._derive = torch.compile(derive_state, dynamic=False)

    def snapshot(self) -> dict[str, torch.Tensor]:
        """Copies of the quantities evaluation reads (taken before auto-reset overwrites a world)."""
        keys = ("base_pos_w", "base_yaw", "body_z_w", "tilt_rad", "foot_contact", "nonfoot_contact", "trunk_contact",
                "base_lin_vel_w")
        return {k: getattr(self, k).clone() for k in keys}


def derive_state(qpos, qvel, geom_xpos, qpos_adr, dof_adr, foot_geom_ids, g1, g2, world, valid,
                 foot_of_geom, trunk_of_geom, floor: int, n: int):
    """The arithmetic of `RobotState.update`, pure (no mutation), so torch.compile can fuse it.

    Returns `(rot [N,3,3], base_lin_vel_b [N,3], base_yaw [N], tilt_rad [N], joint_pos [N,nu],
    joint_vel [N,nu], foot_pos_w [N,4,3], foot_contact [N,4] bool, nonfoot_contact [N] bool, trunk_contact [N] bool)`.
    Contacts: `(g1, g2, world, valid)` is the flat contact pool (`BatchedSim.contact_pairs`); a
    touching pair with the floor counts for the foot it names, or as a non-foot contact, and also as a
    trunk contact when the geom belongs to the trunk body (`trunk_of_geom [ngeom] bool`).
    """
    rot = quat_to_matrix(qpos[:, 3:7])
    base_lin_vel_b = torch.einsum("nji,nj->ni", rot, qvel[:, 0:3])
    base_yaw = torch.atan2(rot[:, 1, 0], rot[:, 0, 0])
    tilt_rad = torch.acos(rot[:, 2, 2].clamp(-1.0, 1.0))  # angle(body z, world z)
    with_floor = valid & ((g1 == floor) | (g2 == floor))
    other = torch.where(g1 == floor, g2, g1)
    foot = foot_of_geom[other]
    is_foot = with_floor & (foot >= 0)
    foot_hits = torch.zeros(n * 4, device=qpos.device).scatter_add(0, world * 4 + foot.clamp_min(0), is_foot.float())
    nonfoot_hits = torch.zeros(n, device=qpos.device).scatter_add(0, world, (with_floor & (foot < 0)).float())
    trunk_hits = torch.zeros(n, device=qpos.device).scatter_add(0, world, (with_floor & trunk_of_geom[other]).float())
    return (rot, base_lin_vel_b, base_yaw, tilt_rad, qpos[:, qpos_adr], qvel[:, dof_adr],
            geom_xpos[:, foot_geom_ids], foot_hits.view(-1, 4) > 0, nonfoot_hits > 0, trunk_hits > 0)

