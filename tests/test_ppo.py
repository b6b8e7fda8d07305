"""tailwarp.ppo.SyncFreePPO and tailwarp.ppo_graphed.GraphedPPO: rsl_rl's PPO update, the same numbers, without
host reads in its loop (and, on CUDA, as one replayed graph; on the CPU GraphedPPO runs the graph's loop eagerly:
its fixed buffers, its permutation and its pinned normaliser buffers are what is tested here)."""

from __future__ import annotations

import copy

import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from tailwarp.ppo import SyncFreePPO, _adapted_lr
from tailwarp.ppo_graphed import GraphedPPO

N, T, OBS, ACT = 64, 8, 7, 3


def _obs(gen: torch.Generator) -> TensorDict:
    return TensorDict({"policy": torch.randn(N, OBS, generator=gen), "critic": torch.randn(N, OBS + 2, generator=gen)},
                      batch_size=[N])


def _build(cls, **alg_kwargs):
    torch.manual_seed(0)
    obs = _obs(torch.Generator().manual_seed(1))
    groups = {"actor": ["policy"], "critic": ["critic"]}
    dist = {"class_name": "GaussianDistribution", "init_std": 1.0, "std_type": "scalar"}
    actor = MLPModel(obs, groups, "actor", ACT, hidden_dims=[32, 16], activation="elu", obs_normalization=True,
                     distribution_cfg=dist)
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[32, 16], activation="elu", obs_normalization=True)
    storage = RolloutStorage("rl", N, T, obs, [ACT], "cpu")
    return cls(actor, critic, storage, device="cpu", **alg_kwargs)


def _rollout_and_update(alg, seed: int) -> dict:
    """One rollout of random env data (the same for every algorithm given the seed), then update()."""
    gen = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    obs = _obs(gen)
    with torch.inference_mode():
        for _ in range(T):
            alg.act(obs)
            obs = _obs(gen)
            rewards = torch.randn(N, generator=gen)
            dones = (torch.rand(N, generator=gen) < 0.1).float()
            alg.process_env_step(obs, rewards, dones, {"time_outs": (torch.rand(N, generator=gen) < 0.05).float()})
        alg.compute_returns(obs)
    return alg.update()


def _params(alg) -> list[torch.Tensor]:
    return [p.detach().clone() for p in list(alg.actor.parameters()) + list(alg.critic.parameters())]


@pytest.mark.parametrize("cls", [SyncFreePPO, GraphedPPO])
@pytest.mark.parametrize("desired_kl,schedule", [(0.01, "adaptive"), (1e-6, "adaptive"), (10.0, "adaptive"),
                                                 (0.01, "fixed")])
def test_the_update_gives_rsl_rls_numbers(desired_kl, schedule, cls):
    kw = {"desired_kl": desired_kl, "schedule": schedule}
    stock, fast = _build(PPO, **kw), _build(cls, **kw)
    assert fast.fast_update
    for p, q in zip(_params(stock), _params(fast)):
        assert torch.equal(p, q)
    for it in range(3):
        losses_stock = _rollout_and_update(stock, seed=10 + it)
        losses_fast = _rollout_and_update(fast, seed=10 + it)
        assert losses_fast.keys() == losses_stock.keys()
        for k in losses_stock:
            assert losses_fast[k] == pytest.approx(losses_stock[k], rel=1e-4, abs=1e-6), k
        assert fast.learning_rate == pytest.approx(stock.learning_rate, rel=1e-5)
        for p, q in zip(_params(stock), _params(fast)):
            torch.testing.assert_close(q, p, rtol=1e-4, atol=1e-5)
    # the cases moved the learning rate down, up and not at all
    if schedule == "fixed":
        assert stock.learning_rate == 1e-3 and fast.learning_rate == pytest.approx(1e-3)  # float32 on the device
    elif desired_kl == 1e-6:
        assert stock.learning_rate < 1e-3
    elif desired_kl == 10.0:
        assert stock.learning_rate > 1e-3


def test_the_update_reads_the_device_once(monkeypatch):
    """rsl_rl's update reads back 4 values per mini-batch; SyncFreePPO's one list after the loop."""
    reads = {"n": 0}
    for name in ("item", "tolist", "__bool__", "__float__"):
        original = getattr(torch.Tensor, name)

        def counted(self, *a, _original=original, **k):
            reads["n"] += 1
            return _original(self, *a, **k)
        monkeypatch.setattr(torch.Tensor, name, counted)
    counts = {}
    for cls in (PPO, SyncFreePPO, GraphedPPO):
        alg = _build(cls)
        _rollout_and_update(alg, seed=3)  # a first update, so that the KL is non-zero
        gen = torch.Generator().manual_seed(4)
        obs = _obs(gen)
        with torch.inference_mode():
            for _ in range(T):
                alg.act(obs)
                alg.process_env_step(obs, torch.randn(N, generator=gen), torch.zeros(N), {})
            alg.compute_returns(obs)
        reads["n"] = 0
        alg.update()
        counts[cls.__name__] = reads["n"]
    mini_batches = 5 * 4
    assert counts["PPO"] >= 4 * mini_batches
    assert counts["SyncFreePPO"] == 1 and counts["GraphedPPO"] == 1


def test_graphed_ppo_keeps_the_tensors_a_graph_reads():
    """A CUDA graph reads the addresses it was captured with: GraphedPPO's loop reads fixed copies of the
    storage, and the normaliser's ``_std`` (which rsl_rl rebinds at every update) stays the same tensor,
    holding the value rsl_rl's PPO computes."""
    stock, graphed = _build(PPO), _build(GraphedPPO)
    assert not graphed.graphed  # the CPU runs the loop eagerly
    _rollout_and_update(stock, seed=20)
    _rollout_and_update(graphed, seed=20)
    buffers = {name: b for name, b in graphed.actor.named_buffers()}
    fixed = {k: v for k, v in graphed._static.items() if isinstance(v, torch.Tensor)}
    stock_std_before = stock.actor.obs_normalizer._std
    for seed in (21, 22):
        _rollout_and_update(stock, seed=seed)
        _rollout_and_update(graphed, seed=seed)
        assert stock.actor.obs_normalizer._std is not stock_std_before  # rsl_rl rebinds it...
        for name, b in graphed.actor.named_buffers():  # ...GraphedPPO keeps every buffer's tensor
            assert b is buffers[name], name
        torch.testing.assert_close(graphed.actor.obs_normalizer._std, stock.actor.obs_normalizer._std)
        torch.testing.assert_close(graphed.critic.obs_normalizer._std, stock.critic.obs_normalizer._std)
        assert all(graphed._static[k] is v for k, v in fixed.items())
    # the fixed copy of the storage is this rollout's, and the permutation a permutation
    torch.testing.assert_close(graphed._static["actions"], graphed.storage.actions.flatten(0, 1))
    assert torch.equal(graphed._static["perm"].sort().values, torch.arange(N * T))
    # loading a checkpoint drops any graph and its pins (the optimizer's state tensors are new)
    graphed._pinned[(0, "x")] = torch.zeros(1)
    graphed.load(copy.deepcopy(stock.save()), None, strict=True)
    assert graphed._graph is None and not graphed._warmed and graphed._pinned == {}


def test_adapted_lr_is_rsl_rls_rule():
    lr = torch.tensor(1e-3)
    assert _adapted_lr(lr, torch.tensor(0.03), 0.01).item() == pytest.approx(1e-3 / 1.5)
    assert _adapted_lr(lr, torch.tensor(0.001), 0.01).item() == pytest.approx(1.5e-3)
    assert _adapted_lr(lr, torch.tensor(0.0), 0.01).item() == pytest.approx(1e-3)  # zero KL: unchanged
    assert _adapted_lr(lr, torch.tensor(0.01), 0.01).item() == pytest.approx(1e-3)
    assert _adapted_lr(torch.tensor(1.2e-5), torch.tensor(1.0), 0.01).item() == pytest.approx(1e-5)
    assert _adapted_lr(torch.tensor(9e-3), torch.tensor(1e-5), 0.01).item() == pytest.approx(1e-2)


@pytest.mark.parametrize("src,dst", [(SyncFreePPO, PPO), (PPO, SyncFreePPO), (SyncFreePPO, SyncFreePPO),
                                     (GraphedPPO, PPO), (PPO, GraphedPPO), (GraphedPPO, SyncFreePPO)])
def test_checkpoints_are_interchangeable_with_rsl_rls_ppo(src, dst):
    a = _build(src, desired_kl=1e-6)
    _rollout_and_update(a, seed=5)
    saved = copy.deepcopy(a.save())
    assert all(isinstance(g["lr"], float) for g in saved["optimizer_state_dict"]["param_groups"])
    b, ref = _build(dst, desired_kl=1e-6), _build(PPO, desired_kl=1e-6)
    b.load(copy.deepcopy(saved), None, strict=True)
    ref.load(copy.deepcopy(saved), None, strict=True)
    assert b.learning_rate == pytest.approx(a.learning_rate)
    # training goes on from the checkpoint as rsl_rl's PPO would
    assert _rollout_and_update(b, seed=6)["value"] == pytest.approx(_rollout_and_update(ref, seed=6)["value"], rel=1e-4)
    for p, q in zip(_params(ref), _params(b)):
        torch.testing.assert_close(q, p, rtol=1e-4, atol=1e-5)


def test_other_optimizers_and_extensions_run_rsl_rls_update():
    for cls in (SyncFreePPO, GraphedPPO):
        alg = _build(cls, optimizer="sgd")
        assert not alg.fast_update
        assert set(_rollout_and_update(alg, seed=7)) == {"value", "surrogate", "entropy"}
        assert isinstance(alg.learning_rate, float)


def test_training_runs_with_it_and_resumes_across_the_two(tmp_path):
    """`agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO` trains through tailwarp's runner; its run
    resumes with rsl_rl's PPO and back (the checkpoints are interchangeable)."""
    import json

    from conftest import compose

    import dummy_env
    from tailwarp.runner import train

    tiny = ["debug=tiny", "agent.num_steps_per_env=8", "agent.save_interval=2", "num_envs=8",
            "agent.actor.hidden_dims=[32,32]", "agent.critic.hidden_dims=[32,32]", f"run_root={tmp_path}"]
    fast = "agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO"
    run = train(compose(*tiny, fast, "max_iterations=2"), env_factory=dummy_env.make_env)
    train(compose(*tiny, f"resume={run}", "agent.algorithm.class_name=PPO", "max_iterations=3"),
          env_factory=dummy_env.make_env)
    train(compose(*tiny, f"resume={run}", fast, "max_iterations=4"), env_factory=dummy_env.make_env)
    graphed = "agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO"
    train(compose(*tiny, f"resume={run}", graphed, "max_iterations=6"), env_factory=dummy_env.make_env)
    m = json.loads((run / "manifest.json").read_text())
    assert m["iterations_done"] == 6 and m["finished"]


def test_its_config_validates_against_rsl_rls_signature(compose_cfg):
    import inspect

    from tailwarp.config import ConfigError, validate_config

    assert inspect.signature(SyncFreePPO.__init__) == inspect.signature(PPO.__init__)
    assert inspect.signature(GraphedPPO.__init__) == inspect.signature(PPO.__init__)
    validate_config(compose_cfg("agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO"))
    validate_config(compose_cfg("agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO"))
    with pytest.raises(ConfigError, match="learning_rat.*learning_rate"):
        validate_config(compose_cfg("agent.algorithm.class_name=tailwarp.ppo:SyncFreePPO",
                                    "+agent.algorithm.learning_rat=1e-3"))
    with pytest.raises(ConfigError, match="agent.algorithm.class_name: cannot resolve 'tailwarp.ppo:SyncFrePPO'"):
        validate_config(compose_cfg("agent.algorithm.class_name=tailwarp.ppo:SyncFrePPO"))


def test_sync_free_gaussian_samples_rsl_rls_numbers():
    """tailwarp.distributions.SyncFreeGaussian draws what rsl_rl's GaussianDistribution draws from the same
    generator state, without torch.normal's host check of the std; everything else is rsl_rl's."""
    from rsl_rl.modules.distribution import GaussianDistribution

    from tailwarp.distributions import SyncFreeGaussian

    for std_type in ("scalar", "log"):
        stock, free = GaussianDistribution(ACT, init_std=0.7, std_type=std_type), SyncFreeGaussian(
            ACT, init_std=0.7, std_type=std_type)
        mean = torch.randn(N, ACT, generator=torch.Generator().manual_seed(2))
        stock.update(mean)
        free.update(mean)
        torch.manual_seed(5)
        a = stock.sample()
        torch.manual_seed(5)
        b = free.sample()
        assert torch.equal(a, b) and b.shape == (N, ACT) and not b.requires_grad
        assert torch.equal(stock.log_prob(a), free.log_prob(b)) and torch.equal(stock.entropy, free.entropy)
        # a different draw gives different numbers (the sample is really random)
        assert not torch.equal(free.sample(), b)


def test_training_runs_with_the_sync_free_gaussian(tmp_path, compose_cfg):
    from conftest import compose

    import dummy_env
    from tailwarp.config import validate_config
    from tailwarp.runner import train

    gauss = "agent.actor.distribution_cfg.class_name=tailwarp.distributions:SyncFreeGaussian"
    validate_config(compose_cfg(gauss))
    tiny = ["debug=tiny", "agent.num_steps_per_env=8", "num_envs=8", "agent.actor.hidden_dims=[32,32]",
            "agent.critic.hidden_dims=[32,32]", f"run_root={tmp_path}", "max_iterations=2"]
    run = train(compose(*tiny, gauss, "agent.algorithm.class_name=tailwarp.ppo_graphed:GraphedPPO"),
                env_factory=dummy_env.make_env)
    assert (run / "model_2.pt").is_file()


def test_the_fast_agent_preset_is_ppo_with_the_three_changes(compose_cfg):
    """`agent=ppo_fast` is conf/agent/ppo.yaml with GraphedPPO, SyncFreeGaussian and no check_for_nan; every
    other key is the same, and it validates."""
    from omegaconf import OmegaConf

    from tailwarp.config import validate_config

    stock, fast = compose_cfg(), compose_cfg("agent=ppo_fast")
    validate_config(fast)
    assert fast.agent.algorithm.class_name == "tailwarp.ppo_graphed:GraphedPPO"
    assert fast.agent.actor.distribution_cfg.class_name == "tailwarp.distributions:SyncFreeGaussian"
    assert fast.agent.check_for_nan is False and stock.agent.check_for_nan is True
    a, b = OmegaConf.to_container(stock.agent), OmegaConf.to_container(fast.agent)
    for d in (a, b):
        del d["algorithm"]["class_name"], d["actor"]["distribution_cfg"]["class_name"], d["check_for_nan"]
    assert a == b
