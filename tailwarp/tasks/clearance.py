"""How far geoms reach down: the world height of each geom's lowest point, batched over worlds.

Used by the arm's floor-clearance term (`rewards.arm_floor_clearance`). For a geom with rotation R
(`geom_xmat`, columns = the geom's axes in the world frame) and centre height z, the lowest point is
z − extent with, by geom type (MuJoCo's `geom_size` conventions):
- box (half sizes s): Σ_i |R[2,i]| s_i;
- capsule (radius r, half length h): |R[2,2]| h + r;
- cylinder (radius r, half length h): |R[2,2]| h + r·sqrt(1 − R[2,2]²);
- sphere (radius r): r; ellipsoid: sqrt(Σ_i (R[2,i] s_i)²).
Exact for these types; other types (meshes) fall back to their bounding sphere `geom_rbound`.
"""

from __future__ import annotations

import mujoco
import numpy as np
import torch


class GeomExtent:
    """Lowest-point heights of a fixed set of geoms. `lowest_z(geom_xpos, geom_xmat) -> [N, G]`."""

    def __init__(self, mjm: mujoco.MjModel, geom_ids, device: torch.device):
        ids = np.asarray(geom_ids, dtype=np.int64)
        g = len(ids)
        box_w = np.zeros((g, 3))      # Σ_i |R[2,i]| · box_w[i]
        ell_w = np.zeros((g, 3))      # sqrt(Σ_i (R[2,i] · ell_w[i])²)
        axis_w = np.zeros(g)          # |R[2,2]| · axis_w
        disk_w = np.zeros(g)          # sqrt(1 − R[2,2]²) · disk_w
        const = np.zeros(g)
        gt = mujoco.mjtGeom
        for j, gid in enumerate(ids):
            kind, size = int(mjm.geom_type[gid]), mjm.geom_size[gid]
            if kind == gt.mjGEOM_BOX:
                box_w[j] = size
            elif kind == gt.mjGEOM_CAPSULE:
                axis_w[j], const[j] = size[1], size[0]
            elif kind == gt.mjGEOM_CYLINDER:
                axis_w[j], disk_w[j] = size[1], size[0]
            elif kind == gt.mjGEOM_SPHERE:
                const[j] = size[0]
            elif kind == gt.mjGEOM_ELLIPSOID:
                ell_w[j] = size
            else:
                const[j] = mjm.geom_rbound[gid]
        as_t = lambda a: torch.tensor(a, dtype=torch.float32, device=device)  # noqa: E731
        self.geom_ids = torch.tensor(ids, dtype=torch.long, device=device)
        self._box, self._ell, self._axis, self._disk, self._const = map(as_t, (box_w, ell_w, axis_w, disk_w, const))

    @classmethod
    def of_bodies(cls, mjm: mujoco.MjModel, body_ids, device: torch.device) -> "GeomExtent":
        """The colliding geoms (contype or conaffinity set) of the given bodies; none for an empty list."""
        bodies = set(int(b) for b in body_ids)
        ids = [g for g in range(mjm.ngeom)
               if int(mjm.geom_bodyid[g]) in bodies and (mjm.geom_contype[g] or mjm.geom_conaffinity[g])]
        return cls(mjm, ids, device)

    def __len__(self) -> int:
        return int(self.geom_ids.shape[0])

    def lowest_z(self, geom_xpos: torch.Tensor, geom_xmat: torch.Tensor) -> torch.Tensor:
        """`[N, G]` world heights (m) of each geom's lowest point; `geom_xpos [N, ngeom, 3]`,
        `geom_xmat [N, ngeom, 3, 3]` (the simulator's views)."""
        z = geom_xpos[:, self.geom_ids, 2]
        rz = geom_xmat[:, self.geom_ids, 2, :]  # [N, G, 3]: world z of each geom axis
        extent = (rz.abs() * self._box).sum(-1) + ((rz * self._ell) ** 2).sum(-1).sqrt()
        r22 = rz[..., 2].abs()
        extent = extent + r22 * self._axis + (1.0 - r22**2).clamp_min(0.0).sqrt() * self._disk + self._const
        return z - extent
