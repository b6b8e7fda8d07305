"""Policy export (ONNX/TorchScript vs the checkpoint's actor) and the play video."""

import copy
import json

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

N_ENVS, N_ACT = 4, 5
GROUP_DIMS = {"policy": 7, "extra": 3, "critic": 11}


class TinyEnv(VecEnv):
    """Just enough of a VecEnv for OnPolicyRunner to build its models (no simulator)."""

    def __init__(self):
        self.num_envs, self.num_actions, self.max_episode_length = N_ENVS, N_ACT, 10
        self.episode_length_buf = torch.zeros(N_ENVS, dtype=torch.long)
        self.device, self.cfg = "cpu", {}

    def get_observations(self):
        return TensorDict({g: torch.randn(N_ENVS, d) for g, d in GROUP_DIMS.items()}, batch_size=[N_ENVS])

    def step(self, actions):  # pragma: no cover - exporting never steps the env
        raise RuntimeError("this stand-in env only sizes the networks; it is never stepped")


def _agent_cfg(actor_groups):
    return {
        "num_steps_per_env": 4, "save_interval": 10,
        "obs_groups": {"actor": list(actor_groups), "critic": ["critic"]},
        "algorithm": {"class_name": "PPO"},
        "actor": {"class_name": "MLPModel", "hidden_dims": [16, 8], "activation": "elu", "obs_normalization": True,
                  "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 1.0}},
        "critic": {"class_name": "MLPModel", "hidden_dims": [16, 8], "activation": "elu", "obs_normalization": True},
    }


def _layout(actor_groups):
    lay = {g: [[f"{g}_a", GROUP_DIMS[g] - 2], [f"{g}_b", 2]] for g in GROUP_DIMS}
    lay["actions"] = [f"joint_{i}" for i in range(N_ACT)]
    return lay


@pytest.fixture(params=[["policy"], ["policy", "extra"]], ids=["one_group", "two_groups"])
def tiny_checkpoint(tmp_path, request):
    torch.manual_seed(0)
    groups = request.param
    agent = _agent_cfg(groups)
    runner = OnPolicyRunner(TinyEnv(), copy.deepcopy(agent), log_dir=None, device="cpu")
    actor = runner.alg.get_policy()
    # non-trivial normaliser statistics so the export must carry them
    d = actor.obs_dim
    actor.obs_normalizer._mean.copy_(torch.randn(1, d))
    actor.obs_normalizer._std.copy_(torch.rand(1, d) + 0.5)
    path = tmp_path / "run" / "model_3.pt"
    path.parent.mkdir()
    runner.save(str(path), infos={"observation_layout": _layout(groups)})
    return path, runner, agent, groups


@pytest.mark.filterwarnings("ignore:`torch.jit.load` is deprecated")
def test_export_onnx_and_jit_match_checkpoint(tmp_path, tiny_checkpoint):
    import onnxruntime as ort

    from tailwarp.eval import export_policy

    path, runner, agent, groups = tiny_checkpoint
    cfg = OmegaConf.create({"checkpoint": str(path), "out": str(tmp_path / "exp"), "agent": agent,
                            "task": {"name": "turn"}, "robot": {"name": "none"}, "device": "cpu"})
    out = export_policy(cfg)
    for name in ("policy.onnx", "policy.onnx.data", "policy.pt", "observation_layout.json", "policy_export.json"):
        assert (out / name).is_file(), name
    assert json.loads((out / "observation_layout.json").read_text()) == _layout(groups)
    info = json.loads((out / "policy_export.json").read_text())
    assert info["input"]["groups"] == groups and info["output"]["dim"] == N_ACT

    policy = runner.get_inference_policy("cpu")
    sess = ort.InferenceSession(str(out / "policy.onnx"))
    jit = torch.jit.load(str(out / "policy.pt"))
    gen = torch.Generator().manual_seed(1)
    for _ in range(8):
        obs = TensorDict({g: 3 * torch.randn(1, dd, generator=gen) for g, dd in GROUP_DIMS.items()}, batch_size=[1])
        with torch.no_grad():
            ref = policy(obs).numpy()
        flat = torch.cat([obs[g] for g in groups], dim=-1)  # the documented flat input
        got = sess.run(["actions"], {"obs": flat.numpy()})[0]
        np.testing.assert_allclose(got, ref, atol=1e-5, rtol=0)
        np.testing.assert_allclose(jit(flat).detach().numpy(), ref, atol=1e-5, rtol=0)
    assert np.abs(ref).max() > 1e-3  # a non-degenerate policy


def test_rebuilt_actor_equals_runner_policy(tiny_checkpoint):
    from tailwarp.eval.policy import build_actor, load_checkpoint

    path, runner, agent, groups = tiny_checkpoint
    actor, g = build_actor(load_checkpoint(path), {"agent": agent})
    assert g == groups
    obs = TensorDict({k: torch.randn(6, d) for k, d in GROUP_DIMS.items()}, batch_size=[6])
    with torch.no_grad():
        torch.testing.assert_close(actor(obs), runner.get_inference_policy("cpu")(obs))


def test_missing_checkpoint_names_the_path(tmp_path):
    from tailwarp.eval import export_policy

    missing = tmp_path / "nope" / "model_9.pt"
    cfg = OmegaConf.create({"checkpoint": str(missing), "out": None, "task": {"name": "turn"},
                            "robot": {"name": "none"}})
    with pytest.raises(FileNotFoundError, match=str(missing)):
        export_policy(cfg)
    (tmp_path / "empty_run").mkdir()
    cfg.checkpoint = str(tmp_path / "empty_run")
    with pytest.raises(FileNotFoundError, match="empty_run"):
        export_policy(cfg)


# ------------------------------------------------------------------------------------------- video
BOX_XML = """<mujoco><worldbody><light pos="0 0 3"/><geom type="plane" size="5 5 .1" rgba=".6 .6 .6 1"/>
<body name="box" pos="0 0 .5"><freejoint/><geom type="box" size=".2 .1 .05" rgba="1 0 0 1"/></body>
</worldbody></mujoco>"""


def _box_qpos(n):
    q = np.zeros((n, 7))
    q[:, 0] = np.linspace(0.0, 2.0, n)  # slides along x: the tracking camera keeps it centred
    q[:, 2] = 0.5
    q[:, 3] = 1.0
    return q


def test_gl_backend_renders_here():
    from tailwarp.eval.play import ensure_gl_backend

    assert ensure_gl_backend() in ("egl", "osmesa", "glfw", "glx")


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_decodes_with_expected_frame_count(tmp_path, suffix):
    import imageio.v3 as iio
    import mujoco

    from tailwarp.eval.play import render_qpos, write_video

    m = mujoco.MjModel.from_xml_string(BOX_XML)
    frames = render_qpos(m, _box_qpos(12), track_body=1, width=160, height=128)
    assert len(frames) == 12 and frames[0].shape == (128, 160, 3) and frames[0].dtype == np.uint8
    # the red box is in the middle of every frame (camera tracking), not just the first
    for f in (frames[0], frames[-1]):
        red = (f[..., 0].astype(int) - f[..., 1].astype(int)) > 40
        rows, cols = np.nonzero(red)
        assert red.sum() > 100
        assert abs(rows.mean() - 64) < 20 and abs(cols.mean() - 80) < 20
    path = write_video(frames, tmp_path / f"v{suffix}", fps=50)
    decoded = list(iio.imiter(path))
    assert len(decoded) == 12
    assert decoded[0].shape[:2] == (128, 160)


def test_mode_play_writes_a_video_of_the_rollout(tmp_path, compose_cfg):
    import imageio.v3 as iio

    from tailwarp.eval import run_play
    from test_eval import fresh_checkpoint

    cfg = compose_cfg("task=aerial", "robot=none", "device=cpu", "mode=play", f"out={tmp_path / 'play'}")
    cfg.checkpoint = str(fresh_checkpoint(cfg, tmp_path / "run" / "model_0.pt"))
    # 0.3 s of the 1.5 m drop: still in the air (no contact can end it early), 0.3 / 0.02 + 1 frames
    video = run_play(cfg, seconds=0.3, width=320, height=240)
    assert video == tmp_path / "play" / "aerial_none.mp4"
    frames = list(iio.imiter(video))
    assert len(frames) == int(round(0.3 / cfg.sim.control_dt)) + 1
    assert frames[0].shape == (240, 320, 3)
    assert frames[0].std() > 5  # a rendered scene, not a blank frame
