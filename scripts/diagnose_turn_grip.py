"""What limits the turn's grip? The feet's contact forces and the arm's angular momentum in the 135° turn.

    python scripts/diagnose_turn_grip.py CKPT_OR_FOLDER [...] [--labels a b ...] [--speed 4.5] [--repeats 32]
        [--out table.json]
    python scripts/diagnose_turn_grip.py --from-json a.json [...]   (pool earlier --out files)

Session 17 found the push-out following how much of the floor's friction the base's motion uses (mean
|a| / μg 0.58–0.81; scripts/diagnose_turn_reward.py, friction_use). Read from the path alone, that
cannot say why a policy stops short of μg: its feet may slide at the edge of the friction cone, be in
the air, push against each other, or push in a direction that does not stop the push-out. And the
paper credits the arm with letting the robot "withstand greater centrifugal force": a tail can only do
that by taking up angular momentum the feet's forces put into the body. This measures both, in the
evaluation's turn protocol (tailwarp.eval.protocols.run_turn, the checkpoint's config.yaml with the
constraint rules off, mean actions), from the command to the push-out's moment, for every episode that
did not fall. Each control step's state (qpos, qvel, ctrl) is replayed through C MuJoCo's mj_forward on
the same model, and mj_contactForce gives each contact's force:

- ``load``: mean Σ foot normal force / (m g), m the whole robot's mass;
- ``grip``: mean |Σ foot tangential force| / (μ Σ foot normal force): 1 if every foot pushed at the
  edge of its cone in one direction;
- ``useful``: the same, counting only the horizontal force against the base's *wrong* velocity (its
  horizontal velocity less the part along the commanded heading, if forward): what stops the push-out;
- ``at_cone``: share of the feet's floor contacts pushing at ≥ 95 % of μ F_n (at the edge: sliding or
  about to);
- ``feet``: mean number of feet on the floor; ``other_force``: share of the floor's normal force on
  bodies other than the feet (knees, trunk, arm);
- ``roll_deg`` / ``pitch_deg``: the trunk's peak |roll| / |pitch| (ZYX angles; roll about its heading);
  ``roll_out_deg``: its peak roll toward the outside of the turn (negative if it only leant in);
- ``arm_L`` / ``body_L`` (N·m·s): the peak change, from the command, of the angular momentum about the
  whole robot's centre of mass, roll / pitch components in the trunk's heading frame: ``arm_L`` the part
  the arm's joint motion carries (the robot's angular momentum less that of the same state with the arm's
  joint velocities set to 0, so an arm carried rigidly by the trunk has none), ``body_L`` the rest. What
  the arm's swing takes up, the trunk and legs do not have to. The arm-free robot has no ``arm_L``.

Printed: the table (means over each checkpoint's turns), then each measure's Spearman rank correlation
with the push-out over the checkpoints (their means against their medians) and over all turns, and per
robot (``none``, ``widowx``, ``widowx-locked``, ...: from each checkpoint's config) over its turns.
``--from-json`` pools earlier ``--out`` files instead of measuring; ``--plot FILE.png`` draws the
push-out of each checkpoint against its useful share and its peak outward roll, one colour per robot.

When in the turn is the grip lost? ``--profile FILE.png`` (and a table) follows, per robot, two things
control step by control step from the command, averaged over the turns still before their push-out's
moment: the feet's horizontal force against the wrong velocity as a fraction of μ m g (``brake``: the
deceleration of that velocity the floor gives, 1 at the cone's edge with the weight on the feet) and the
number of feet on the floor. Each episode's steps are kept in the ``--out`` file (``brake_profile``,
``feet_profile``; files written before session 19 have none and are left out of the profile).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import mujoco
import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from diagnose_turn_reward import (checked_labels, config_folder, load_out_files, pushout_moment_s, spearman,  # noqa: E402
                                  turn_checkpoints_parser, write_out_file)

from tailwarp.env import make_env  # noqa: E402
from tailwarp.eval.policy import build_actor, policy_fn  # noqa: E402
from tailwarp.eval.protocols import TurnSettings, folder_eval_config, run_turn  # noqa: E402
from tailwarp.runs import load_policy_checkpoint  # noqa: E402

AT_CONE = 0.95  # a contact at ≥ this fraction of μ F_n counts as at the cone's edge
KEYS = ("load", "grip", "useful", "at_cone", "feet", "other_force", "roll_deg", "roll_out_deg", "pitch_deg",
        "arm_L_roll", "arm_L_pitch", "body_L_roll", "body_L_pitch")
PROFILES = ("brake_profile", "feet_profile")  # per control step from the command (--profile)


class GripProbe:
    """Contact forces and angular momenta of one robot state, through C MuJoCo on ``robot.mjm``."""

    def __init__(self, robot):
        self.m = robot.mjm
        self.d = mujoco.MjData(self.m)
        self.feet = set(int(g) for g in robot.foot_geom_ids)
        self.floor = int(robot.floor_geom_id)
        self.root = int(robot.trunk_body_id)
        self.arm_dofs = np.asarray(robot.dof_adr)[np.asarray(robot.arm_ids, dtype=int)]
        self.mass = float(self.m.body_subtreemass[self.root])
        self.mu = float(self.m.geom_friction[self.floor, 0])
        self._f6 = np.zeros(6)

    def state(self, qpos, qvel, ctrl) -> dict:
        """Forces (N, world frame) on the feet and elsewhere, the trunk's orientation and the angular
        momenta about the robot's centre of mass (world frame) in the state (qpos, qvel, ctrl)."""
        m, d = self.m, self.d
        d.qpos[:], d.qvel[:], d.ctrl[:] = qpos, qvel, ctrl
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        feet, other_n = [], 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if self.floor not in (g1, g2):
                continue
            mujoco.mj_contactForce(m, d, i, self._f6)
            frame = c.frame.reshape(3, 3)  # rows: normal (geom1 -> geom2), two tangents
            force = frame.T @ self._f6[:3] * (1.0 if g2 != self.floor else -1.0)  # on the robot's geom
            if (g2 if g1 == self.floor else g1) in self.feet:
                feet.append((force, float(self._f6[0]), float(np.linalg.norm(self._f6[1:3]))))
            else:
                other_n += float(self._f6[0])
        R = d.xmat[self.root].reshape(3, 3).copy()
        L_total = d.subtree_angmom[self.root].copy()  # about the whole robot's centre of mass
        if self.arm_dofs.size:  # L is linear in qvel: the arm joints' own motion carries the difference
            d.qvel[self.arm_dofs] = 0.0
            mujoco.mj_comVel(m, d)
            mujoco.mj_subtreeVel(m, d)
            L_arm = L_total - d.subtree_angmom[self.root]
        else:
            L_arm = np.full(3, np.nan)
        return {"feet": feet, "other_n": other_n, "R": R, "L_total": L_total, "L_arm": L_arm,
                "vel": np.array(qvel[:2], dtype=float)}


def heading_axes(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The trunk's heading frame's x (forward) and y (left) axes in the world, horizontal."""
    yaw = math.atan2(R[1, 0], R[0, 0])
    return np.array([math.cos(yaw), math.sin(yaw), 0.0]), np.array([-math.sin(yaw), math.cos(yaw), 0.0])


def roll_pitch_deg(R: np.ndarray) -> tuple[float, float]:
    """ZYX roll and pitch (degrees) of a rotation matrix."""
    return math.degrees(math.atan2(R[2, 1], R[2, 2])), math.degrees(math.asin(max(-1.0, min(1.0, -R[2, 0]))))


def wrong_velocity(vel: np.ndarray, heading: float) -> np.ndarray:
    """The part of a horizontal velocity that takes the base off the ideal path along ``heading``: all
    of it but the forward component along the heading (a backward one counts as wrong too)."""
    u = np.array([math.cos(heading), math.sin(heading)])
    return vel - max(float(vel @ u), 0.0) * u


def _body_L(state: dict) -> np.ndarray:
    """The trunk and legs' share of a state's angular momentum (all of it for the arm-free robot)."""
    return state["L_total"] - state["L_arm"] if np.isfinite(state["L_arm"]).all() else state["L_total"]


def episode_grip(states: list[dict], heading: float, mass: float, mu: float, turn_sign: float = 1.0,
                 g: float = 9.81) -> dict:
    """The module docstring's measures over one episode's ``states`` (the command's first), for a turn to
    the left (``turn_sign`` +1) or right (−1) onto ``heading``."""
    load, grip, useful, feet, other, roll, pitch, at_cone, contacts = [], [], [], [], [], [], [], 0, 0
    brake = []
    first, dL = states[0], {"arm": [], "body": []}
    for s in states:
        fn = sum(n for _, n, _ in s["feet"])
        ft = sum((f[:2] for f, _, _ in s["feet"]), np.zeros(2))
        load.append(fn / (mass * g))
        grip.append(float(np.linalg.norm(ft)) / (mu * fn) if fn > 0 else 0.0)
        w = wrong_velocity(s["vel"], heading)
        wn = float(np.linalg.norm(w))
        against = float(-ft @ w) / wn if wn > 1e-6 else 0.0  # the feet's horizontal force against w (N)
        useful.append(against / (mu * fn) if fn > 0 else 0.0)
        brake.append(against / (mu * mass * g))
        feet.append(len(s["feet"]))
        other.append(s["other_n"] / (s["other_n"] + fn) if s["other_n"] + fn > 0 else 0.0)
        at_cone += sum(1 for _, n, t in s["feet"] if n > 0 and t >= AT_CONE * mu * n)
        contacts += len(s["feet"])
        r, p = roll_pitch_deg(s["R"])
        roll.append(r); pitch.append(abs(p))
        x, y = heading_axes(s["R"])
        for part, L, L0 in (("arm", s["L_arm"], first["L_arm"]), ("body", _body_L(s), _body_L(first))):
            dL[part].append((float((L - L0) @ x), float((L - L0) @ y)))
    out = {"load": float(np.mean(load)), "grip": float(np.mean(grip)), "useful": float(np.mean(useful)),
           "at_cone": at_cone / contacts if contacts else math.nan, "feet": float(np.mean(feet)),
           "other_force": float(np.mean(other)), "roll_deg": float(np.abs(roll).max()),
           # + roll lowers the trunk's right side: the outside of a left turn
           "roll_out_deg": float(max(turn_sign * r for r in roll)), "pitch_deg": float(max(pitch)),
           "brake_profile": brake, "feet_profile": feet}
    for part in ("arm", "body"):
        a = np.abs(np.array(dL[part]))
        out[f"{part}_L_roll"], out[f"{part}_L_pitch"] = float(a[:, 0].max()), float(a[:, 1].max())
    return out


def measure(path: Path, speed: float, repeats: int) -> dict:
    """Per-episode grip measures (KEYS) of the checkpoint or folder ``path``, and its push-outs."""
    cfg = folder_eval_config(config_folder(path))
    env = make_env(cfg, num_envs=repeats)
    try:
        actor, _ = build_actor(load_policy_checkpoint(path), cfg, env.get_observations())
        act = policy_fn(actor)
        sim, recorded = env.sim, []

        def policy(obs):
            recorded.append((sim.qpos.cpu().numpy().copy(), sim.qvel.cpu().numpy().copy(),
                             sim.ctrl.cpu().numpy().copy()))  # the state the action is chosen in, t = k·dt
            return act(obs)

        traces, _ = run_turn(env, policy, TurnSettings(speeds_mps=(speed,), repeats=repeats))
        probe = GripProbe(env.robot)
        t = env.dt * np.arange(len(recorded))
        ok = [i for i, tr in enumerate(traces) if tr.fell_at_s is None]
        rows = []
        for i in ok:
            tr = traces[i]
            steps = np.nonzero((t >= tr.t_cmd - 1e-9) & (t <= pushout_moment_s(tr) + 1e-9))[0]
            states = [probe.state(*(r[i] for r in recorded[k])) for k in steps]
            sign = math.copysign(1.0, math.remainder(tr.heading_after_rad - tr.heading_before_rad, math.tau))
            rows.append(episode_grip(states, tr.heading_after_rad, probe.mass, probe.mu, sign))
        robot = str(cfg.robot.name) + ("-locked" if cfg.robot.get("arm_locked", False) else "")
        return {"checkpoint": str(path), "robot": robot, "speed_mps": speed, "episodes": len(traces), "falls": len(traces) - len(ok),
                "pushout_m": [traces[i].metrics()["pushout_max_m"] for i in ok], "step_s": env.dt,
                **{k: [r[k] for r in rows] for k in KEYS + PROFILES}}
    finally:
        env.close()


def _mean(values) -> float:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else math.nan


def table(results: list[dict], labels: list[str]) -> str:
    head = ("| checkpoint | falls | median push-out (m) | load | grip | useful | at cone | feet | other force "
            "| roll / outward roll / pitch peak (°) | arm ΔL roll / pitch (N·m·s) | body ΔL roll / pitch (N·m·s) |")
    lines = [head, "|" + "---|" * 12]
    for r, label in zip(results, labels):
        m = {k: _mean(r[k]) for k in KEYS}
        push = f"{np.median(r['pushout_m']):.2f}" if r["pushout_m"] else "–"
        lines.append(f"| {label} | {r['falls']}/{r['episodes']} | {push} | {m['load']:.2f} | {m['grip']:.2f} | "
                     f"{m['useful']:.2f} | {m['at_cone']:.2f} | {m['feet']:.2f} | {m['other_force']:.3f} | "
                     f"{m['roll_deg']:.1f} / {m['roll_out_deg']:+.1f} / {m['pitch_deg']:.1f} | {m['arm_L_roll']:.3f} / {m['arm_L_pitch']:.3f} | "
                     f"{m['body_L_roll']:.3f} / {m['body_L_pitch']:.3f} |")
    return "\n".join(lines)


def correlations(results: list[dict]) -> str:
    """Each measure's Spearman correlation with the push-out: over the checkpoints, over all their turns,
    and per robot over its turns (with the robot's mean)."""
    lines = [f"Spearman against the push-out, over {len(results)} checkpoints (means against medians) and their turns:"]
    push = np.concatenate([r["pushout_m"] for r in results])
    med = np.array([np.median(r["pushout_m"]) if r["pushout_m"] else math.nan for r in results])
    for k in KEYS:
        x = np.array([_mean(r[k]) for r in results])
        e = np.concatenate([np.asarray(r[k], float) for r in results])
        ok, eok = np.isfinite(x) & np.isfinite(med), np.isfinite(e)
        lines.append(f"- {k}: checkpoints {spearman(x[ok], med[ok]):+.2f} (n={ok.sum()}), "
                     f"turns {spearman(e[eok], push[eok]):+.2f} (n={eok.sum()})")
    robots = sorted({r.get("robot", "?") for r in results})
    lines.append("Per robot, over its turns: the mean (Spearman against the push-out):")
    for robot in robots:
        rs = [r for r in results if r.get("robot", "?") == robot]
        p = np.concatenate([r["pushout_m"] for r in rs])
        parts = []
        for k in KEYS:
            e = np.concatenate([np.asarray(r[k], float) for r in rs])
            ok = np.isfinite(e)
            if ok.sum() >= 3:
                parts.append(f"{k} {e[ok].mean():.2f} ({spearman(e[ok], p[ok]):+.2f})")
        lines.append(f"- {robot} ({len(rs)} checkpoints, {p.size} turns, median push-out "
                     f"{np.median(p) if p.size else math.nan:.2f} m): " + "; ".join(parts))
    return "\n".join(lines)


PLOTTED = (("useful", "useful share of the feet's friction (mean)"), ("roll_out_deg", "peak outward roll (°, mean)"))


def plot(results: list[dict], path: Path) -> None:
    """Median push-out of each checkpoint against its mean of each PLOTTED measure, coloured by robot."""
    from tailwarp.eval.figures import save_figure  # sets the Agg backend  # noqa: I001

    import matplotlib.pyplot as plt

    robots = sorted({r.get("robot", "?") for r in results})
    fig, axes = plt.subplots(1, len(PLOTTED), figsize=(5 * len(PLOTTED), 4), sharey=True)
    for ax, (key, title) in zip(axes, PLOTTED):
        for i, robot in enumerate(robots):
            rs = [r for r in results if r.get("robot", "?") == robot and r["pushout_m"]]
            ax.scatter([_mean(r[key]) for r in rs], [np.median(r["pushout_m"]) for r in rs], color=f"C{i}", label=robot)
        ax.set_xlabel(title)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"median push-out at {results[0]['speed_mps']:g} m/s (m)")
    axes[0].legend()
    fig.suptitle(f"135° turns, {len(results)} checkpoints (scripts/diagnose_turn_grip.py)")
    print(f"wrote {save_figure(fig, path)}")


def profiles(results: list[dict]) -> dict:
    """Per robot: the control step (s) and, per step from the command, the mean ``brake`` and feet on the
    floor over the turns that reach it, and how many do. Results without profiles are left out."""
    out = {}
    for robot in sorted({r.get("robot", "?") for r in results}):
        rs = [r for r in results if r.get("robot", "?") == robot and r.get("brake_profile")]
        if not rs:
            continue
        steps = {float(r["step_s"]) for r in rs}
        if len(steps) > 1:
            raise SystemExit(f"--profile: {robot}'s checkpoints have different control steps {sorted(steps)}")
        episodes = [(np.asarray(b, float), np.asarray(f, float)) for r in rs
                    for b, f in zip(r["brake_profile"], r["feet_profile"])]
        n = max(len(b) for b, _ in episodes)
        count = np.zeros(n)
        sums = np.zeros((2, n))
        for b, f in episodes:
            count[: len(b)] += 1
            sums[0, : len(b)] += b
            sums[1, : len(f)] += f
        out[robot] = {"step_s": steps.pop(), "brake": sums[0] / count, "feet": sums[1] / count, "turns": count}
    return out


def profile_table(prof: dict, every_s: float = 0.04, until_s: float = 0.6) -> str:
    """The profiles at every ``every_s`` up to ``until_s`` after the command: brake / feet (turns)."""
    robots = list(prof)
    lines = ["When the grip is lost: the feet's force against the wrong velocity / (μ m g), and feet on the floor, "
             "by time from the command (mean over the turns not yet at their push-out's moment; their number):",
             "| t (s) | " + " | ".join(robots) + " |", "|---|" + "---|" * len(robots)]
    t = 0.0
    while t <= until_s + 1e-9:
        cells = []
        for robot in robots:
            p = prof[robot]
            k = round(t / p["step_s"])
            cells.append(f"{p['brake'][k]:.2f} / {p['feet'][k]:.1f} ({int(p['turns'][k])})" if k < len(p["turns"]) else "–")
        lines.append(f"| {t:.2f} | " + " | ".join(cells) + " |")
        t += every_s
    return "\n".join(lines)


def plot_profile(prof: dict, path: Path) -> None:
    """``brake`` and feet on the floor against the time from the command, one line per robot."""
    from tailwarp.eval.figures import save_figure  # sets the Agg backend  # noqa: I001

    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    for i, (robot, p) in enumerate(prof.items()):
        keep = p["turns"] >= max(3, 0.2 * p["turns"][0])  # drop the tail few turns reach
        t = p["step_s"] * np.arange(len(p["turns"]))[keep]
        axes[0].plot(t, p["brake"][keep], color=f"C{i}", label=f"{robot} ({int(p['turns'][0])} turns)")
        axes[1].plot(t, p["feet"][keep], color=f"C{i}")
    axes[0].axhline(1.0, color="k", ls=":", lw=1)
    axes[0].set_ylabel("force against the wrong velocity / (μ m g)")
    axes[1].set_ylabel("feet on the floor")
    for ax in axes:
        ax.set_xlabel("time from the command (s)")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle("When in the 135° turn the feet brake the wrong velocity (scripts/diagnose_turn_grip.py --profile)")
    print(f"wrote {save_figure(fig, path)}")


def report(results: list[dict], labels: list[str], args) -> None:
    print(table(results, labels))
    print(correlations(results))
    if args.plot:
        plot(results, args.plot)
    if args.profile:
        prof = profiles(results)
        if not prof:
            raise SystemExit("--profile: none of these results has per-step profiles (measured before session 19)")
        print(profile_table(prof))
        plot_profile(prof, args.profile)


def main(argv=None) -> None:
    ap = turn_checkpoints_parser(__doc__, repeats=32)
    ap.add_argument("--plot", type=Path, help="also draw push-out against the useful share and outward roll (PNG)")
    ap.add_argument("--profile", type=Path, help="also draw (and tabulate) the braking force and feet down over time (PNG)")
    args = ap.parse_args(argv)
    if args.from_json:
        if args.checkpoints:
            raise SystemExit("--from-json pools earlier measurements; give no checkpoints with it")
        results, labels = load_out_files(args.from_json, "diagnose_turn_grip.py")
        report(results, labels, args)
        return
    labels = checked_labels(args.checkpoints, args.labels)
    torch.manual_seed(0)
    results = []
    for p, label in zip(args.checkpoints, labels):
        print(f"[grip] {label}: {args.repeats} turns of 135° at {args.speed:g} m/s ...", flush=True)
        results.append(measure(p, args.speed, args.repeats))
    if args.out:  # first: what was measured is kept whatever the report does
        write_out_file(args.out, labels, results)
    report(results, labels, args)


if __name__ == "__main__":
    main()
