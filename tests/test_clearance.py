"""The geoms' lowest points (tailwarp/tasks/clearance.py) and the arm's floor-clearance term."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import torch

from envtools import compose_cfg
from tailwarp.robots import build_robot
from tailwarp.tasks.clearance import GeomExtent
from tailwarp.terms import get_term


def _brute_lowest(m, d, g, n=720):
    """Lowest world z of geom g by its corners / rims, sampled (boxes: the 8 corners, exact)."""
    R, p, s = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], m.geom_size[g]
    t = m.geom_type[g]
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * s
        return (p + corners @ R.T)[:, 2].min()
    if t == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = np.array([[0, 0, -s[1]], [0, 0, s[1]]])
        return (p + ends @ R.T)[:, 2].min() - s[0]
    if t == mujoco.mjtGeom.mjGEOM_CYLINDER:
        a = np.linspace(0, 2 * np.pi, n, endpoint=False)
        rim = np.stack([s[0] * np.cos(a), s[0] * np.sin(a), np.zeros(n)], 1)
        pts = np.concatenate([rim + [0, 0, s[1]], rim - [0, 0, s[1]]])
        return (p + pts @ R.T)[:, 2].min()
    if t == mujoco.mjtGeom.mjGEOM_SPHERE:
        return p[2] - s[0]
    raise AssertionError(f"geom type {t} not in the arm models")


@pytest.mark.parametrize("robot", ["widowx", "viperx"])
def test_lowest_points_match_the_geoms_corners_in_random_poses(robot):
    cfg = compose_cfg(f"robot={robot}")
    rb = build_robot(cfg.robot, cfg.sim)
    m, d = rb.mjm, mujoco.MjData(rb.mjm)
    ext = GeomExtent.of_bodies(m, rb.arm_body_ids, torch.device("cpu"))
    assert len(ext) >= 6  # base, shoulder, links, gripper
    types = {int(m.geom_type[g]) for g in ext.geom_ids.tolist()}
    assert {mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER} <= types
    rng = np.random.default_rng(0)
    xpos, xmat, want = [], [], []
    for _ in range(5):
        d.qpos[:] = m.qpos0
        d.qpos[3:7] = rng.normal(size=4)
        d.qpos[3:7] /= np.linalg.norm(d.qpos[3:7])  # a random trunk orientation
        d.qpos[7:] += rng.uniform(-1.0, 1.0, size=m.nq - 7)
        mujoco.mj_kinematics(m, d)
        xpos.append(d.geom_xpos.copy()), xmat.append(d.geom_xmat.reshape(-1, 3, 3).copy())
        want.append([_brute_lowest(m, d, g) for g in ext.geom_ids.tolist()])
    got = ext.lowest_z(torch.tensor(np.array(xpos), dtype=torch.float32), torch.tensor(np.array(xmat), dtype=torch.float32))
    np.testing.assert_allclose(got.numpy(), np.array(want), atol=2e-4)


def test_no_arm_has_no_geoms():
    cfg = compose_cfg("robot=none")
    rb = build_robot(cfg.robot, cfg.sim)
    assert len(GeomExtent.of_bodies(rb.mjm, rb.arm_body_ids, torch.device("cpu"))) == 0


class _Ext:
    def __init__(self, z):
        self.z = z

    def __len__(self):
        return self.z.shape[1]

    def lowest_z(self, geom_xpos, geom_xmat):
        return self.z


def test_arm_floor_clearance_sums_squared_shortfalls():
    from types import SimpleNamespace

    z = torch.tensor([[0.5, 0.30, 0.25], [0.05, 0.15, 0.40]])  # lowest points of three arm geoms, two worlds
    env = SimpleNamespace(num_envs=2, device=torch.device("cpu"), arm_geoms=_Ext(z), sim=SimpleNamespace(geom_xpos=None, geom_xmat=None))
    f = get_term("reward", "arm_floor_clearance")(env, height_m=0.25)
    assert f.tolist() == pytest.approx([0.0, 0.2**2 + 0.1**2])
    env.arm_geoms = _Ext(torch.zeros(2, 0))
    assert get_term("reward", "arm_floor_clearance")(env).tolist() == [0.0, 0.0]


def test_arm_clearance_experiment_is_paper_aerial_plus_the_term():
    paper = compose_cfg("experiment=paper_aerial", "robot=viperx")
    cfg = compose_cfg("experiment=aerial_arm_clearance", "robot=viperx")
    term = cfg.task.rewards.constraint.arm_clearance
    assert term.fn == "arm_floor_clearance" and term.k.air < 0 and term.k.ground < 0
    assert "arm_clearance" not in paper.task.rewards.constraint
    from omegaconf import OmegaConf

    plain = OmegaConf.to_container(cfg)
    del plain["task"]["rewards"]["constraint"]["arm_clearance"]
    assert plain == OmegaConf.to_container(paper)  # nothing else differs
