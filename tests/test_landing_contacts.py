"""A hard touch-down on MuJoCo's soft floor, and the shank's collision capsule (session 5).

Dropped upright from 1.5 m, a foot sinks up to ~3 cm into the floor. With the MJCF's shank capsule
(ending 0.155 m below the knee, 9 mm from the foot sphere's surface) the shanks then touch the
floor at touch-down although the legs still stand, and the paper's body-contact rule ends the drop.
With `robot.legs.shank_collision_end_m: 0.115` (the default now) only the feet touch.
"""

from __future__ import annotations


import torch
from envtools import load_script

lf = load_script("landing_feasibility")

KNEE = [3 * leg + 2 for leg in range(4)]  # leg actions: (abad, hip, knee) per leg


def _shank_contact_at_touchdown(shank_end: str) -> tuple[bool, bool]:
    """(non-foot contact within 3 control steps of the first foot contact, feet touched at all)."""
    # the aerial training config with every rule off (watch the contacts; nothing ends the drop)
    cfg = lf.compose("none", 1, leg_rules=False, overrides=(f"robot.legs.shank_collision_end_m={shank_end}",))
    env = lf.make_env(cfg, num_envs=1)
    try:
        env.reset_all(start={"height_m": torch.tensor([1.5]), "angle_deg": torch.tensor([0.0])})
        action = torch.zeros(1, env.num_actions)
        action[:, KNEE] = -3.0  # knee target 0.9 rad straighter than the stand: the legs hold longer
        touched, nonfoot = None, False
        for k in range(40):
            env.step(action)
            if touched is None and bool(env.state.foot_contact.any()):
                touched = k
            if touched is not None and k - touched <= 3:
                nonfoot |= bool(env.state.nonfoot_contact.any())
        return nonfoot, touched is not None
    finally:
        env.close()


def test_mjcf_shank_meets_the_floor_at_a_hard_touchdown_the_shorter_one_does_not():
    assert _shank_contact_at_touchdown("null") == (True, True)
    assert _shank_contact_at_touchdown("0.115") == (False, True)
