"""scripts/plot_balance_checkpoints.py on hand-written balance metrics: no simulator."""

from __future__ import annotations

import csv
import json

import pytest

from envtools import load_script

pb = load_script("plot_balance_checkpoints")


def _metrics(folder, checkpoint, survival, task="balance", walked=0.9):
    folder.mkdir(parents=True)
    m = {"task": task, "checkpoint": checkpoint, "survival_rate": survival, "survival_rate_in_training_region": survival / 2}
    if walked is not None:  # metrics written before session 20 lack the speed walked
        m["speed_before_impulse_mps_median"] = walked
    (folder / "metrics.json").write_text(json.dumps(m))


def test_points_are_grouped_by_run_and_ordered_by_iteration(tmp_path):
    run = "/r/runs_x/balance/widowx-locked/stage1/20261215-001113-seed0"
    _metrics(tmp_path / "a" / "late", f"{run}/model_658.pt", 0.40)
    _metrics(tmp_path / "b" / "early", f"{run}/policies/model_150.pt", 0.25)  # a pack's policy: the same run
    _metrics(tmp_path / "b" / "bare", "/r/runs_x/balance/none/stage1/20261215-001042-seed1/model_696.pt", 0.36)
    _metrics(tmp_path / "b" / "copy", "/r/.unpack/runs_x/balance/widowx-locked/stage1/20261215-001113-seed0/model_403.pt", 0.3)
    # another run of the same robot and seed is another line
    _metrics(tmp_path / "b" / "other", "/r/runs_y/balance/none/stage1/20261216-000000-seed1/model_10.pt", 0.1, walked=None)
    points = pb.collect([tmp_path / "a", tmp_path / "b"])
    lr = "widowx-locked 20261215-001113-seed0"
    assert [(p["run"], p["iteration"], p["survival"]) for p in points] == [
        ("none 20261215-001042-seed1", 696, 0.36), ("none 20261216-000000-seed1", 10, 0.1),
        (lr, 150, 0.25), (lr, 403, 0.3), (lr, 658, 0.40)]
    assert pb.main([str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "f.png"),
                    "--csv", str(tmp_path / "p.csv"), "--ref", "paper, WidowX=0.815"]) == 0
    assert (tmp_path / "f.png").stat().st_size > 10_000
    rows = list(csv.DictReader((tmp_path / "p.csv").open()))
    assert [(r["run"], r["iteration"], r["survival_50_100"]) for r in rows][0] == ("none 20261215-001042-seed1", "696", "0.18")


def test_bad_input_is_named(tmp_path, capsys):
    with pytest.raises(FileNotFoundError, match="no <label>/metrics.json"):
        pb.collect([tmp_path])
    _metrics(tmp_path / "t" / "x", "/r/model_5.pt", 0.1, task="turn")
    with pytest.raises(ValueError, match="not a balance evaluation"):
        pb.collect([tmp_path / "t"])
    _metrics(tmp_path / "z" / "x", "/r/runs/zoo/balance-none/policy.pt", 0.1)
    with pytest.raises(ValueError, match="not a model_<iteration>.pt"):
        pb.collect([tmp_path / "z"])
    for bad in ("no-rate", "paper=81.5"):  # a percentage where a fraction is wanted
        with pytest.raises(SystemExit):
            pb.main([str(tmp_path / "z"), "--out", str(tmp_path / "f.png"), "--ref", bad])
        assert "RATE a fraction in [0, 1]" in capsys.readouterr().err


def test_earlier_points_files_are_merged_and_new_evaluations_win(tmp_path):
    run = "/r/runs_x/balance/widowx/stage1/20261215-001113-seed0"
    _metrics(tmp_path / "old" / "a", f"{run}/model_100.pt", 0.20)
    _metrics(tmp_path / "old" / "b", f"{run}/model_200.pt", 0.30, walked=None)
    assert pb.main([str(tmp_path / "old"), "--out", str(tmp_path / "f.png"), "--csv", str(tmp_path / "old.csv")]) == 0
    _metrics(tmp_path / "new" / "b", f"{run}/model_200.pt", 0.35)  # the same checkpoint evaluated again
    _metrics(tmp_path / "new" / "c", f"{run}/policies/model_300.pt", 0.40)
    assert pb.main([str(tmp_path / "new"), "--from-csv", str(tmp_path / "old.csv"), "--out", str(tmp_path / "g.png"),
                    "--csv", str(tmp_path / "all.csv")]) == 0
    rows = list(csv.DictReader((tmp_path / "all.csv").open()))
    assert [(r["iteration"], r["survival"]) for r in rows] == [("100", "0.2"), ("200", "0.35"), ("300", "0.4")]
    earlier = pb.read_points_csv(tmp_path / "old.csv")
    assert earlier[1]["walked_mps"] is None and earlier[0]["walked_mps"] == 0.9  # a missing speed stays missing
    assert pb.main(["--from-csv", str(tmp_path / "all.csv"), "--out", str(tmp_path / "h.png")]) == 0  # CSV alone
    (tmp_path / "bad.csv").write_text("run,iteration\nx,1\n")
    with pytest.raises(ValueError, match="not a points file"):
        pb.read_points_csv(tmp_path / "bad.csv")
    with pytest.raises(SystemExit):
        pb.main(["--out", str(tmp_path / "i.png")])


def test_an_offset_puts_a_continued_run_where_its_policy_stands(tmp_path, capsys):
    # session 26: runs started with init_from from another run's iteration-850 checkpoint count from 0
    _metrics(tmp_path / "e" / "a", "/r/runs_g/balance/widowx/stage1/20261215-110218-seed0/model_391.pt", 0.47)
    _metrics(tmp_path / "e" / "b", "/r/runs_g/balance/none/stage1/20261215-110147-seed0/model_446.pt", 0.43)
    _metrics(tmp_path / "e" / "c", "/r/runs_x/balance/none/stage1/20261215-001042-seed0/model_943.pt", 0.44)
    assert pb.main([str(tmp_path / "e"), "--offset", "20261215-110218=850", "--offset", "110147=943",
                    "--out", str(tmp_path / "f.png"), "--csv", str(tmp_path / "p.csv")]) == 0
    rows = {(r["run"], r["iteration"]) for r in csv.DictReader((tmp_path / "p.csv").open())}
    assert rows == {("widowx 20261215-110218-seed0", "1241"), ("none 20261215-110147-seed0", "1389"),
                    ("none 20261215-001042-seed0", "943")}  # the run matched by no pattern keeps its count
    with pytest.raises(ValueError, match="matches 2 --offset patterns"):
        pb.offset_points(pb.collect([tmp_path / "e"]), [("110218", 1), ("seed0", 2)])
    with pytest.raises(SystemExit):
        pb.main([str(tmp_path / "e"), "--out", str(tmp_path / "g.png"), "--offset", "seed0=-5"])
    assert "PATTERN=N" in capsys.readouterr().err


def test_a_continued_run_shares_its_robot_and_seed_colour_dashed():
    assert pb.colours_key("widowx 20261215-110218-seed0") == pb.colours_key("widowx 20261215-001113-seed0")
    assert pb.colours_key("widowx 20261215-110218-seed0") != pb.colours_key("widowx-locked 20261215-110218-seed0")
    assert pb.colours_key("widowx 20261215-110218-seed0") != pb.colours_key("widowx 20261215-110218-seed1")
