"""experiment=turn_arm_free: Table I's motion penalties as the paper's in the run section, the legs' only
in the turn section (conf/experiment/turn_arm_free.yaml)."""

from __future__ import annotations

from types import SimpleNamespace

import torch
from conftest import compose
from omegaconf import OmegaConf

from tailwarp.config import validate_config
from tailwarp.managers import RewardManager

SECTIONS = ["run", "turn"]


def _fake_env(n: int = 3, legs: int = 12, arm: int = 6):
    g = torch.Generator().manual_seed(0)
    d = legs + arm
    return SimpleNamespace(
        device=torch.device("cpu"), num_envs=n,
        all_ids=torch.arange(d), leg_ids=torch.arange(legs), arm_ids=torch.arange(legs, d),
        state=SimpleNamespace(joint_vel=torch.randn(n, d, generator=g), torque=torch.randn(n, d, generator=g),
                              joint_pos=torch.randn(n, d, generator=g)),
        nominal_joint_pos=torch.zeros(d),
        q_des=torch.randn(n, d, generator=g), q_des_prev=torch.randn(n, d, generator=g),
    )


def _general_penalty(cfg, env, section: int, legs_only: bool = False) -> torch.Tensor:
    """reward_factor·r_neg_gen per world in one section (additive combine, general block only)."""
    rewards = OmegaConf.create({"reward_factor": 1.0, "combine": "additive",
                                "general": OmegaConf.to_container(cfg.task.rewards.general)})
    if legs_only:  # the paper's terms on the legs only: what turn_arm_free must leave in the turn section
        for spec in rewards.general.values():
            if spec.fn in ("joint_vel_sq", "torque_sq", "action_smoothness"):
                spec.params = {"joints": "legs"}
    rm = RewardManager(env, rewards, SECTIONS)
    masks = torch.zeros(env.num_envs, len(SECTIONS))
    masks[:, section] = 1.0
    return rm.compute(masks)


def test_turn_arm_free_frees_the_arm_in_the_turn_section_only():
    paper = compose("experiment=paper_turn_stage2", "robot=widowx")
    free = compose("experiment=turn_arm_free", "robot=widowx")
    validate_config(free)
    env = _fake_env()
    run, turn = SECTIONS.index("run"), SECTIONS.index("turn")
    assert torch.allclose(_general_penalty(free, env, run), _general_penalty(paper, env, run))
    assert torch.allclose(_general_penalty(free, env, turn), _general_penalty(paper, env, turn, legs_only=True))
    # the arm's share is real: in the turn section the paper's penalty is larger than the preset's
    assert (_general_penalty(paper, env, turn) < _general_penalty(free, env, turn) - 1e-3).all()
    # nothing else differs from paper_turn_stage2
    a, b = OmegaConf.to_container(free), OmegaConf.to_container(paper)
    a["task"]["rewards"].pop("general"), b["task"]["rewards"].pop("general")
    assert a == b


def test_turn_yaw_clipped_changes_only_the_yaw_rate_form():
    """experiment=turn_yaw_clipped is turn_arm_free with yaw_rate's form `clipped`, nothing else."""
    base, clipped = compose("experiment=turn_arm_free"), compose("experiment=turn_yaw_clipped")
    validate_config(clipped)
    assert base.task.rewards.objective.yaw_rate.params.form == "saturating"
    assert clipped.task.rewards.objective.yaw_rate.params.form == "clipped"
    a, b = OmegaConf.to_container(base, resolve=True), OmegaConf.to_container(clipped, resolve=True)
    b["task"]["rewards"]["objective"]["yaw_rate"]["params"]["form"] = "saturating"
    assert a == b


def test_turn_yaw_clipped_fall_adds_only_the_fall_penalties():
    """experiment=turn_yaw_clipped_fall is turn_yaw_clipped with a penalty on body_contact and tilt, nothing else."""
    clipped, fall = compose("experiment=turn_yaw_clipped"), compose("experiment=turn_yaw_clipped_fall")
    validate_config(fall)
    terms = fall.task.terminations
    assert terms.body_contact.penalty < 0 and terms.tilt.penalty < 0
    assert not terms.time_out.get("penalty")
    assert not clipped.task.terminations.body_contact.get("penalty") and not clipped.task.terminations.tilt.get("penalty")
    a, b = OmegaConf.to_container(clipped, resolve=True), OmegaConf.to_container(fall, resolve=True)
    for rule in ("body_contact", "tilt"):
        del b["task"]["terminations"][rule]["penalty"]
        a["task"]["terminations"][rule].pop("penalty", None)
    assert a == b



def _one_term_added(experiment: str, group: str, name: str):
    """Compose ``experiment`` and check it is turn_arm_free plus the one reward term ``group.name``;
    returns the term."""
    base, cfg = compose("experiment=turn_arm_free"), compose(f"experiment={experiment}")
    validate_config(cfg)
    assert name not in base.task.rewards[group]
    term = cfg.task.rewards[group][name]
    a, b = OmegaConf.to_container(base, resolve=True), OmegaConf.to_container(cfg, resolve=True)
    del b["task"]["rewards"][group][name]
    assert a == b
    return term


def test_turn_pushout_adds_only_the_pushout_constraint():
    """experiment=turn_pushout is turn_arm_free plus one constraint term, pushout_distance with k < 0."""
    term = _one_term_added("turn_pushout", "constraint", "pushout")
    assert term.fn == "pushout_distance" and float(term.k) < 0


def test_turn_path_heading_adds_only_the_path_heading_objective():
    """experiment=turn_path_heading is turn_arm_free plus one objective term, velocity_heading_tracking
    with k > 0 in both sections; Table II's body heading term is unchanged (the helper checks the rest)."""
    term = _one_term_added("turn_path_heading", "objective", "path_heading")
    assert term.fn == "velocity_heading_tracking" and float(term.k.run) > 0 and float(term.k.turn) > 0


def test_turn_roll_out_adds_only_the_outward_roll_constraint_in_the_turn_section():
    """experiment=turn_roll_out is turn_arm_free plus one constraint term, roll_outward_sq with k < 0 in the
    turn section and 0 in the run section (Table II's orientation term unchanged: the helper checks it)."""
    term = _one_term_added("turn_roll_out", "constraint", "roll_out")
    assert term.fn == "roll_outward_sq" and float(term.k.turn) < 0 and float(term.k.run) == 0.0


def test_turn_off_path_adds_only_the_off_path_constraint():
    """experiment=turn_off_path is turn_arm_free plus one constraint term, off_path_speed with k < 0."""
    term = _one_term_added("turn_off_path", "constraint", "off_path")
    assert term.fn == "off_path_speed" and float(term.k) < 0


def test_turn_braking_adds_only_the_off_path_braking_objective():
    """experiment=turn_braking is turn_arm_free plus one objective term, off_path_braking with k > 0 and a
    window after the command."""
    term = _one_term_added("turn_braking", "objective", "braking")
    assert term.fn == "off_path_braking" and float(term.k) > 0 and float(term.params.window_s) > 0
