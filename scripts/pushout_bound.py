"""How small can the turn's push-out be at all? A friction bound for a point mass.

    python scripts/pushout_bound.py [--speeds 2.5,3.0,3.5,4.5] [--mu 0.8] [--turn-deg 135]

The only horizontal force on the robot (trunk, legs and arm together) is the floor's friction, at most
mu·m·g, so its centre of mass accelerates at most mu·g in any horizontal direction, with the arm or
without it. This finds, for a point mass running at v along x when the command comes, the smallest
push-out any acceleration history with |a| <= mu·g can give: the evaluation's definition
(tailwarp.eval.metrics.pushout_max_m: the largest distance from the half-line that starts at the
command position along the new heading). The optimisation: the acceleration's direction per 0.01 s
step over `--horizon` seconds (its magnitude mu·g: using all of it never hurts), Adam on a soft
maximum whose sharpness grows, from `--restarts` random starts; the hard maximum of the best is
printed. Two bounds that need no optimisation bracket it:
- below: the velocity across the new heading, v·sin(turn), must be brought to 0, which takes
  (v·sin(turn))² / (2·mu·g) of distance across it;
- above: braking straight to a stop takes v² / (2·mu·g), and a robot at rest is pushed out no further.

A bound on the centre of mass, not on a robot: feet that slip, a body that tips or legs that cannot
place themselves fast enough push a robot out further. What it says: where the measured push-out is
near the bound, no arm can reduce it (the arm changes no friction); where it is well above, the limit
is the robot's motion, which an arm can change.
"""

from __future__ import annotations

import argparse
import math

import torch

from tailwarp.eval.metrics import pushout_friction_brackets

G = 9.81


def distance_to_ray(p: torch.Tensor, direction: torch.Tensor) -> torch.Tensor:
    """`p [..., 2]` → `[...]`: distance to the half-line from the origin along the unit `direction`
    (perpendicular distance in front of the origin, the distance to the origin behind it), as
    tailwarp.eval.metrics.distance_to_ray, differentiable."""
    s = (p @ direction).clamp(min=0.0)
    return (p - s[..., None] * direction).norm(dim=-1)


def min_pushout(v: float, mu: float = 0.8, turn_deg: float = 135.0, horizon_s: float = 3.0, dt: float = 0.01,
                restarts: int = 64, iters: int = 1500, seed: int = 0) -> float:
    """Smallest push-out (m) of a point mass at speed `v` (m/s) along x with |a| <= mu·g, over
    `horizon_s` after the command (see the module docstring)."""
    gen = torch.Generator().manual_seed(seed)
    a = mu * G
    heading = math.radians(turn_deg)
    e1 = torch.tensor([math.cos(heading), math.sin(heading)])
    n = int(round(horizon_s / dt))
    # start near "brake, and push toward the new heading": the direction between -x and e1
    theta = (heading + math.pi) / 2 + 0.5 * torch.pi * torch.randn(restarts, n, generator=gen)
    theta.requires_grad_(True)
    opt = torch.optim.Adam([theta], lr=0.05)
    for it in range(iters + 1):
        acc = a * torch.stack([torch.cos(theta), torch.sin(theta)], dim=-1)  # [R, n, 2]
        vel = torch.tensor([v, 0.0]) + torch.cumsum(acc * dt, dim=1)
        pos = torch.cumsum(vel * dt, dim=1)
        d = distance_to_ray(pos, e1)
        if it == iters:
            return float(d.detach().max(dim=1).values.min())
        beta = 20.0 + 0.2 * it  # soft maximum, sharper as it goes
        loss = torch.logsumexp(beta * d, dim=1) / beta
        opt.zero_grad()
        loss.sum().backward()
        opt.step()
    raise AssertionError("unreachable")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", default="2.5,3.0,3.5,4.5", help="m/s, comma-separated")
    ap.add_argument("--mu", type=float, default=0.8, help="floor friction (conf/sim/default.yaml: 0.8)")
    ap.add_argument("--turn-deg", type=float, default=135.0)
    ap.add_argument("--horizon", type=float, default=3.0, help="s after the command (the evaluation's after_s)")
    ap.add_argument("--restarts", type=int, default=64)
    ap.add_argument("--iters", type=int, default=1500)
    args = ap.parse_args()
    print(f"point mass, |a| <= {args.mu:g}·g, {args.turn_deg:g}° turn, {args.horizon:g} s after the command")
    print("| speed (m/s) | smallest push-out (m) | below: across-heading stop (m) | above: straight stop (m) |")
    print("|---|---|---|---|")
    for v in (float(x) for x in args.speeds.split(",")):
        lo, hi = pushout_friction_brackets(v, args.mu, args.turn_deg, G)
        best = min_pushout(v, args.mu, args.turn_deg, args.horizon, restarts=args.restarts, iters=args.iters)
        print(f"| {v:g} | {best:.2f} | {lo:.2f} | {hi:.2f} |", flush=True)


if __name__ == "__main__":
    main()
