"""``mode=play``: a video of one rollout of a checkpoint, rendered off-screen with MuJoCo's renderer.

The rollout runs in the env (one world) with the deterministic policy and no termination but the
time-out (a fall is filmed to the end of the scenario, not cut), in the scenario of the
task's evaluation protocol that the paper illustrates: turn — the fastest speed (4.5 m/s) with the
135° command; aerial — the 1.5 m, 105° drop (the paper's Fig. 6); balance — walking at 1 m/s and
a 75 N·s push to the left (y). The trunk's qpos of every control step is copied to a C ``MjData``
(``mj_forward`` for the kinematics) and rendered with a camera tracking the trunk. The video
(mp4 through imageio-ffmpeg, or gif) plays in real time (fps = 1 / control period).

OpenGL without a display: :func:`ensure_gl_backend` picks ``MUJOCO_GL`` — the user's choice if
set, else the first of EGL and OSMesa that can make a context (probed in a subprocess, because a
broken GL stack may crash the process). EGL works on CPU-only machines through Mesa's software
renderer (``libEGL_mesa``) and on NVIDIA GPUs through the driver's EGL; OSMesa needs the system
package ``libosmesa6`` (Debian/Ubuntu).
"""

from __future__ import annotations

import logging
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

logging.getLogger("OpenGL").setLevel(logging.WARNING)  # PyOpenGL's "No OpenGL_accelerate module loaded" info line

_GL_CANDIDATES = ("egl", "osmesa")
_PYOPENGL_PLATFORM = {"egl": "egl", "osmesa": "osmesa", "glfw": None}
_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom type=\"sphere\" size=\".1\"/></worldbody></mujoco>')\n"
    "d = mujoco.MjData(m)\n"
    "r = mujoco.Renderer(m, 16, 16)\n"
    "r.update_scene(d)\n"
    "assert r.render().shape == (16, 16, 3)\n"
)
_chosen_backend: str | None = None


def probe_gl_backend(name: str, timeout_s: float = 60.0) -> bool:
    """Whether ``MUJOCO_GL=name`` can render here (tried in a fresh Python process)."""
    env = dict(os.environ, MUJOCO_GL=name)
    plat = _PYOPENGL_PLATFORM.get(name)
    env.pop("PYOPENGL_PLATFORM", None)
    if plat:
        env["PYOPENGL_PLATFORM"] = plat
    try:
        r = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=timeout_s)
    except (subprocess.TimeoutExpired, OSError):
        return False
    return r.returncode == 0


def ensure_gl_backend() -> str:
    """Choose the OpenGL backend for off-screen rendering and make MuJoCo use it; returns its name.

    ``MUJOCO_GL`` already set: kept. Otherwise the first of ``egl``, ``osmesa`` that works (and
    ``glfw`` if a display is set). If ``mujoco`` was imported before (its backend is fixed at import),
    the renderer's context class is switched to the chosen backend's.
    """
    global _chosen_backend
    if _chosen_backend is not None:
        return _chosen_backend
    name = os.environ.get("MUJOCO_GL", "").strip().lower()
    if not name:
        candidates = list(_GL_CANDIDATES) + (["glfw"] if os.environ.get("DISPLAY") else [])
        for c in candidates:
            if probe_gl_backend(c):
                name = c
                break
        else:
            raise RuntimeError(
                "no OpenGL backend for off-screen rendering works here (tried MUJOCO_GL="
                f"{', '.join(candidates)}). On a machine without a display install EGL (libegl1 + Mesa, "
                "package libegl-mesa0, or the NVIDIA driver) or OSMesa (package libosmesa6), or set MUJOCO_GL.")
        os.environ["MUJOCO_GL"] = name
        if _PYOPENGL_PLATFORM.get(name) and "PYOPENGL_PLATFORM" not in os.environ:
            os.environ["PYOPENGL_PLATFORM"] = _PYOPENGL_PLATFORM[name]
    if "mujoco" in sys.modules:
        _rebind_gl_context(name)
    _chosen_backend = name
    return name


def _rebind_gl_context(name: str) -> None:
    """mujoco picked its GLContext class from MUJOCO_GL at import; point the renderer to ``name``'s."""
    import importlib

    try:
        gl_context = importlib.import_module("mujoco.rendering.classic.gl_context")
    except ImportError:  # other mujoco layouts: nothing to rebind, MUJOCO_GL at import decides
        return
    module = {"egl": "mujoco.egl", "osmesa": "mujoco.osmesa", "glfw": "mujoco.glfw"}.get(name)
    if module is None:
        return
    current = getattr(gl_context, "GLContext", None)
    if current is not None and current.__module__ == module:
        return
    cls = importlib.import_module(module).GLContext
    gl_context.GLContext = cls
    import mujoco

    if hasattr(mujoco, "GLContext"):
        mujoco.GLContext = cls


# --------------------------------------------------------------------------------------------- video
def render_qpos(mjm, qpos: np.ndarray, track_body: int, width: int = 640, height: int = 480,
                distance: float = 2.2, elevation: float = -20.0, azimuth: float = 135.0) -> list[np.ndarray]:
    """Frames ``[H, W, 3] uint8`` of ``qpos [T, nq]`` on ``mjm``, the camera tracking body ``track_body``."""
    ensure_gl_backend()
    import mujoco

    mjm.vis.global_.offwidth = max(int(mjm.vis.global_.offwidth), width)
    mjm.vis.global_.offheight = max(int(mjm.vis.global_.offheight), height)
    data = mujoco.MjData(mjm)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = int(track_body)
    cam.distance, cam.elevation, cam.azimuth = distance, elevation, azimuth
    frames = []
    try:
        renderer = mujoco.Renderer(mjm, height=height, width=width)
    except Exception as e:  # a GL stack that MUJOCO_GL names but this machine lacks
        gl = os.environ.get("MUJOCO_GL", "")
        hint = " (needs the system package libosmesa6)" if gl == "osmesa" else ""
        raise RuntimeError(f"MuJoCo cannot render off-screen with MUJOCO_GL={gl!r}{hint}: {e}. "
                           "Unset MUJOCO_GL to let tailwarp pick a working backend (EGL, then OSMesa).") from e
    with renderer:
        for q in np.asarray(qpos, dtype=float):
            data.qpos[:] = q
            mujoco.mj_forward(mjm, data)
            renderer.update_scene(data, camera=cam)
            frames.append(renderer.render().copy())
    return frames


def write_video(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    """``.mp4`` (H.264 through imageio-ffmpeg) or ``.gif``; returns the path."""
    import imageio.v2 as iio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not frames:
        raise ValueError("no frames to write")
    suffix = path.suffix.lower()
    if suffix == ".mp4":
        with iio.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264", quality=7,
                            pixelformat="yuv420p", macro_block_size=16, ffmpeg_log_level="error") as w:
            for f in frames:
                w.append_data(f)
    elif suffix == ".gif":
        iio.mimsave(path, frames, format="GIF", duration=1000.0 / fps, loop=0)
    else:
        raise ValueError(f"video file must end in .mp4 or .gif, got {path.name}")
    return path


# ------------------------------------------------------------------------------------------ scenario
def _setup_scenario(env, task: str, settings) -> tuple[int, str]:
    """Reset the single world into the task's showcase scenario; returns (control steps, description)."""
    import torch

    dev = env.device
    one = lambda v, dt=torch.float32: torch.tensor([v], dtype=dt, device=dev)  # noqa: E731
    if task == "turn":
        s = settings.turn
        v = max(s.speeds_mps)
        env.reset_all()
        step = int(round(s.command_time_s / env.dt))
        env.commands.set(vx=one(v), vy=one(0.0), turn_angle_rad=one(math.radians(s.turn_angle_deg)),
                         turn_step=one(step, torch.long))
        return step + int(round(s.after_s / env.dt)), f"{v:g} m/s, {s.turn_angle_deg:g}° turn at {s.command_time_s:g} s"
    if task == "aerial":
        s = settings.aerial
        h, a = min(s.heights_m), 105.0 if 105.0 in s.angles_deg else s.angles_deg[0]
        env.reset_all(start={"height_m": one(h), "angle_deg": one(a)})
        return int(round(s.horizon_s / env.dt)), f"drop from {h:g} m at {a:g}°"
    if task == "balance":
        s = settings.balance
        env.reset_all()
        at = int(round(s.impulse_time_s / env.dt))
        env.commands.set(vx=one(s.speed_mps), vy=one(0.0), turn_angle_rad=one(0.0), turn_step=one(-1, torch.long))
        env.events.schedule_impulse(torch.tensor([[0.0, 75.0, 0.0]], device=dev), one(at, torch.long))
        return at + int(round(s.window_s / env.dt)), f"walk at {s.speed_mps:g} m/s, 75 N·s push (y) at {s.impulse_time_s:g} s"
    if task is None:
        env.reset_all()
        return int(round(5.0 / env.dt)), "the task's own commands"
    raise ValueError(f"no play scenario for task {task!r}")


def _no_failure_terminations(cfg) -> None:
    """Play shows the whole scenario: every termination rule but the time-out is switched off (a fall
    is filmed, not cut), in the task and in its per-stage overrides."""
    from omegaconf import open_dict

    blocks = [cfg.task.get("terminations")] + [st.get("terminations") for st in (cfg.task.get("stages") or {}).values()
                                                if st is not None]
    with open_dict(cfg):
        for terms in blocks:
            for name in list((terms or {}).keys()):
                spec = terms[name]
                if spec is not None and not bool(spec.get("time_out", False)):
                    terms[name] = None


def rollout_qpos(env, policy, steps: int) -> tuple[np.ndarray, int | None]:
    """qpos of world 0 after the reset and after each control step, up to its first failure
    (the pose before the env's auto-reset); returns ``(qpos [T, nq], failure step or None)``."""
    import torch

    env.max_episode_length = max(int(env.max_episode_length), steps + 2)
    obs = env.get_observations()
    qpos = [env.sim.qpos[0].detach().to("cpu").numpy().copy()]
    with torch.inference_mode():
        for k in range(1, steps + 1):
            obs, _, dones, _ = env.step(policy(obs).to(env.device))
            if bool(dones[0]):
                return np.stack(qpos), k
            qpos.append(env.sim.qpos[0].detach().to("cpu").numpy().copy())
    return np.stack(qpos), None


def run_play(cfg, seconds: float | None = None, settings=None, width: int = 640, height: int = 480) -> Path:
    """``mode=play``: roll out ``cfg.checkpoint`` in the task's showcase scenario and write a video.

    Output: ``cfg.out`` if it ends in ``.mp4``/``.gif``; else ``<cfg.out or <run>/play>/<task>_<robot>.mp4``.
    ``seconds`` cuts the scenario short (tests). Returns the video path.
    """
    import torch

    from .evaluate import _check_layout, _resolve_device, checkpoint_config, robot_label
    from .policy import _user_path, build_actor, cfg_get, load_checkpoint, policy_fn, resolve_checkpoints, to_plain
    from .protocols import EvalSettings, eval_task_config

    backend = ensure_gl_backend()  # before the env imports anything GL-related
    paths = resolve_checkpoints(cfg)
    if len(paths) != 1:
        raise ValueError(f"mode=play takes one checkpoint, got {len(paths)}")
    path = paths[0]
    ckpt = load_checkpoint(path)
    if settings is None:
        settings = to_plain(cfg_get(cfg, "eval"))
    if not isinstance(settings, EvalSettings):
        settings = EvalSettings.from_mapping(settings)
    ecfg, _ = eval_task_config(checkpoint_config(cfg, path, ckpt))
    _no_failure_terminations(ecfg)
    task = str(cfg_get(ecfg, "task.name"))

    from tailwarp.env import make_env

    seed = int(cfg_get(cfg, "seed", 0))
    torch.manual_seed(seed)
    env = make_env(ecfg, num_envs=1, device=_resolve_device(str(cfg_get(cfg, "device", "auto"))), seed=seed)
    env.keep_final_state = True
    try:
        _check_layout(path, ckpt, env)
        actor, _ = build_actor(ckpt, ecfg, obs=env.get_observations().to("cpu"))
        actor = actor.to(env.device)
        steps, what = _setup_scenario(env, task, settings)
        if seconds is not None:
            steps = min(steps, max(1, int(round(seconds / env.dt))))
        qpos, failed_at = rollout_qpos(env, policy_fn(actor, stochastic=settings.actions == "sample"), steps)
        mjm, trunk, dt = env.robot.mjm, int(env.robot.trunk_body_id), float(env.dt)
    finally:
        env.close()

    frames = render_qpos(mjm, qpos, trunk, width, height)
    out = cfg_get(cfg, "out")
    if out is not None and str(out).lower().endswith((".mp4", ".gif")):
        video = _user_path(Path(out))
    else:
        base = _user_path(Path(out)) if out is not None else path.parent / "play"
        video = base / f"{task}_{robot_label(ecfg)}.mp4"
    write_video(frames, video, fps=1.0 / dt)
    fell = f", fell at {failed_at * dt:.2f} s" if failed_at is not None else ""
    print(f"[play] {path} ({what}{fell}): {len(frames)} frames at {1.0 / dt:g} fps, MUJOCO_GL={backend} -> {video}")
    return video
