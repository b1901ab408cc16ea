"""tlc/Grid-v0 and tlc/Particle-v0 under Gymnasium's checker, seeding, the Rust vector
environment's autoreset and seeding, and pickling."""

from __future__ import annotations

import pickle
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import tlc
import tlc.gym
from tlc.envs import ParticleEnv

CONFIGS = [
    ("tlc/Grid-v0", {}),
    ("tlc/Grid-v0", {"flat": True, "one_hot": False, "reward": "acceptance"}),
    ("tlc/Particle-v0", {}),
    ("tlc/Particle-v0", {"flat": True, "guidance": True, "reward": "progress"}),
    ("tlc/Particle-v0", {"guidance": True, "one_hot": False}),
]


@pytest.mark.parametrize("env_id,kwargs", CONFIGS)
def test_registered_envs_pass_check_env(env_id, kwargs):
    env = gymnasium.make(env_id, **kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    assert [str(w.message) for w in caught] == []
    obs, info = env.reset(seed=1)
    assert obs in env.observation_space and "states" in info
    art = env.unwrapped.artifact
    assert art.is_hierarchical() != kwargs.get("flat", False)


def rollout(env, seed, steps=400, action_seed=0):
    rng = np.random.default_rng(action_seed)
    out = []
    obs, _ = env.reset(seed=seed)
    out.append(obs.tolist())
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample() if False else _action(env, rng))
        out.append((obs.tolist(), r, term, trunc, info["states"]))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.tolist())
    return out


def _action(env, rng):
    if isinstance(env.action_space, gymnasium.spaces.Discrete):
        return int(rng.integers(5))
    return rng.uniform(-1, 1, 2).astype(np.float32)


@pytest.mark.parametrize("env_id", ["tlc/Grid-v0", "tlc/Particle-v0"])
def test_reset_seed_reproduces_episodes(env_id):
    a = rollout(gymnasium.make(env_id), seed=5)
    b = rollout(gymnasium.make(env_id), seed=5)
    c = rollout(gymnasium.make(env_id), seed=6)
    assert a == b
    assert a != c
    # a seeded reset mid-run restarts the same sequence
    env = gymnasium.make(env_id)
    rollout(env, seed=9, steps=50)
    assert rollout(env, seed=5) == a


def test_particle_layout_is_redrawn_every_episode():
    env = ParticleEnv()
    env.reset(seed=0)
    first = env.layout()
    env.reset()
    assert env.layout() != first
    regions, subs = first
    assert len(regions) == 3 and len(subs) == 7


@pytest.mark.parametrize("horizon", [150, 4])
def test_rust_vector_env_equals_sync_vector_env(horizon):
    n = 4
    rust = tlc.gym.make_vec("tlc/Particle-v0", num_envs=n, horizon=horizon)
    sync = SyncVectorEnv([lambda: ParticleEnv(horizon=horizon) for _ in range(n)])
    assert rust.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert sync.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert rust.single_observation_space == sync.single_observation_space
    assert rust.observation_space == sync.observation_space
    assert rust.action_space == sync.action_space
    o1, _ = rust.reset(seed=11)
    o2, _ = sync.reset(seed=11)
    assert np.array_equal(o1, o2)
    rng = np.random.default_rng(0)
    ended = 0
    previous_done = np.zeros(n, dtype=bool)
    for _ in range(400):
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        r1 = rust.step(actions)
        r2 = sync.step(actions)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y)
        obs, rew, term, trunc, infos = r1
        assert obs in rust.observation_space
        # next-step autoreset: the step after an end is a reset with reward 0 and no end
        assert np.all(rew[previous_done] == 0.0)
        assert not np.any(term[previous_done] | trunc[previous_done])
        assert np.array_equal(infos["success"], term & infos["success"])
        previous_done = term | trunc
        ended += int(previous_done.sum())
    assert ended >= n  # every sub-environment ended at least once
    # sub-environment i under seed s is ParticleEnv reset with seed s + i
    rust.reset(seed=20)
    single = ParticleEnv(horizon=horizon)
    first, _ = single.reset(seed=22)
    assert np.array_equal(rust.reset(seed=20)[0][2], first)
    # per-env seeds
    o, _ = rust.reset(seed=[22, None, None, 22])
    assert np.array_equal(o[0], first) and np.array_equal(o[3], first)


def test_vector_env_reset_seed_reproduces():
    def run():
        env = tlc.gym.make_vec("tlc/Particle-v0", num_envs=3, guidance=True)
        obs, _ = env.reset(seed=4)
        rng = np.random.default_rng(1)
        out = [obs]
        for _ in range(200):
            out.extend(env.step(rng.uniform(-1, 1, (3, 2)))[:4])
        return out

    a, b = run(), run()
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_vector_env_reads_actions_of_any_float_layout():
    # float32 (what the action space samples), float64, a strided view and a list step alike
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1, 1, (120, 3, 2)).astype(np.float32)
    layouts = [
        lambda a: a,
        lambda a: a.astype(np.float64),
        lambda a: np.asfortranarray(a.astype(np.float64)),
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],
        lambda a: a.tolist(),
    ]
    runs = []
    for layout in layouts:
        env = tlc.gym.make_vec("tlc/Particle-v0", num_envs=3, horizon=40)
        out = [env.reset(seed=9)[0]]
        for a in actions:
            out.extend(env.step(layout(a))[:4])
        runs.append(out)
    for other in runs[1:]:
        assert all(np.array_equal(x, y) for x, y in zip(runs[0], other))
    with pytest.raises(ValueError):
        env.step(np.zeros((2, 2), dtype=np.float32))


def test_make_vec_passes_other_ids_to_gymnasium():
    env = tlc.gym.make_vec("tlc/Grid-v0", num_envs=2)
    obs, _ = env.reset(seed=0)
    assert obs.shape[0] == 2


def test_pickling_round_trips():
    art = tlc.compile(tlc.PARTICLE_SPEC, flat=True)
    assert pickle.loads(pickle.dumps(art)) == art
    for env in [
        ParticleEnv(artifact=art, guidance=True),
        gymnasium.make("tlc/Grid-v0", reward="potential"),
        gymnasium.make("tlc/Particle-v0"),
    ]:
        clone = pickle.loads(pickle.dumps(env))
        assert rollout(env, seed=3, steps=60) == rollout(clone, seed=3, steps=60)
    vec = tlc.gym.make_vec("tlc/Particle-v0", num_envs=2, horizon=20)
    clone = pickle.loads(pickle.dumps(vec))
    a, _ = vec.reset(seed=1)
    b, _ = clone.reset(seed=1)
    assert np.array_equal(a, b)
    actions = np.full((2, 2), 0.3)
    for _ in range(30):
        assert all(np.array_equal(x, y) for x, y in zip(vec.step(actions)[:4], clone.step(actions)[:4]))


def test_async_vector_env_runs_tlc_envs_in_subprocesses():
    env = gymnasium.vector.AsyncVectorEnv([lambda: ParticleEnv(horizon=10) for _ in range(2)])
    try:
        obs, _ = env.reset(seed=2)
        single, _ = ParticleEnv(horizon=10).reset(seed=3)
        assert np.array_equal(obs[1], single)
        for _ in range(12):
            obs, r, term, trunc, _ = env.step(np.zeros((2, 2), dtype=np.float32))
        assert obs.shape == (2, env.single_observation_space.shape[0])
    finally:
        env.close()


def _lockstep(rust, sync, steps, seed):
    """Steps both vector envs on the same random actions; each step's results, the first four
    (observations, rewards, terminated, truncated) checked equal."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        actions = rng.uniform(-1, 1, (rust.num_envs, 2)).astype(np.float32)
        r1, r2 = rust.step(actions), sync.step(actions)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y)
        yield r1, r2


@pytest.mark.parametrize("horizon", [150, 4])
def test_same_step_autoreset_equals_sync_vector_env(horizon):
    """Issue 27, rows 4 and 5: SAME_STEP autoreset, with `final_obs` and `final_info` as
    Gymnasium 1.x defines them, step for step as SyncVectorEnv's over 1000 steps."""
    n = 4
    same = AutoresetMode.SAME_STEP
    rust = tlc.gym.make_vec(
        "tlc/Particle-v0", num_envs=n, horizon=horizon, vector_kwargs={"autoreset_mode": same}
    )
    sync = SyncVectorEnv([lambda: ParticleEnv(horizon=horizon) for _ in range(n)], autoreset_mode=same)
    assert rust.metadata["autoreset_mode"] == same
    assert np.array_equal(rust.reset(seed=5)[0], sync.reset(seed=5)[0])
    ended = 0
    for r1, r2 in _lockstep(rust, sync, 1000, seed=1):
        done = r1[2] | r1[3]
        i1, i2 = r1[4], r2[4]
        assert ("success" in i1) == ("success" in i2)
        if "success" in i1:
            assert np.array_equal(i1["_success"], i2["_success"])
            assert np.array_equal(i1["success"][~done], i2["success"][~done])
        if done.any():
            ended += int(done.sum())
            assert np.array_equal(i1["_final_obs"], i2["_final_obs"])
            assert np.array_equal(i1["_final_info"], i2["_final_info"])
            for i in np.flatnonzero(done):
                assert np.array_equal(i1["final_obs"][i], i2["final_obs"][i])
                assert i1["final_info"]["success"][i] == i2["final_info"]["success"][i]
        else:
            assert "final_obs" not in i1 and "final_obs" not in i2
    assert ended >= n


def test_gymnasium_make_vec_reaches_the_rust_vector_env():
    """Issue 27, row 4: gymnasium.make_vec gave a SyncVectorEnv; tlc.gym.make_vec refused
    vectorization_mode= and vector_kwargs=."""
    for env in [
        gymnasium.make_vec("tlc/Particle-v0", num_envs=3),
        gymnasium.make_vec("tlc/Particle-v0", num_envs=3, vectorization_mode="vector_entry_point"),
        tlc.gym.make_vec("tlc/Particle-v0", 3, vectorization_mode="vector_entry_point"),
    ]:
        assert isinstance(env, tlc.gym.ParticleVectorEnv) and env.num_envs == 3
    sync = tlc.gym.make_vec("tlc/Particle-v0", 3, vectorization_mode="sync")
    assert isinstance(sync, SyncVectorEnv)
    fast = gymnasium.make_vec("tlc/Particle-v0", num_envs=3, guidance=True)
    assert np.array_equal(fast.reset(seed=2)[0], sync_of(3, guidance=True).reset(seed=2)[0])
    with pytest.raises(tlc.UsageError, match="num_envs"):
        tlc.gym.make_vec("tlc/Particle-v0", num_envs=-1)
    with pytest.raises(tlc.UsageError, match="autoreset_mode"):
        tlc.gym.make_vec("tlc/Particle-v0", 2, vector_kwargs={"autoreset_mode": "disabled"})
    with pytest.raises(tlc.UsageError, match="copy"):
        tlc.gym.make_vec("tlc/Particle-v0", 2, vector_kwargs={"copy": False})


def sync_of(n, **kwargs):
    return SyncVectorEnv([lambda: ParticleEnv(**kwargs) for _ in range(n)])


def _same_infos(a, b, where):
    assert sorted(a) == sorted(b), (where, sorted(a), sorted(b))
    for k in a:
        if isinstance(a[k], dict):
            _same_infos(a[k], b[k], f"{where}.{k}")
        else:
            x, y = a[k], b[k]
            same = [np.asarray(u).tolist() for u in x] == [np.asarray(u).tolist() for u in y]
            assert same and x.dtype == y.dtype, (where, k, x, y)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_full_infos_equal_sync_vector_envs_key_for_key(mode):
    """Issue 27, row 5: `make_vec`'s infos held only `success`; with full_infos they are
    SyncVectorEnv's key for key, resets and ended episodes included, over 1000 steps."""
    n, horizon = 4, 30
    rust = tlc.gym.make_vec(
        "tlc/Particle-v0", n, horizon=horizon, full_infos=True, vector_kwargs={"autoreset_mode": mode}
    )
    sync = SyncVectorEnv([lambda: ParticleEnv(horizon=horizon) for _ in range(n)], autoreset_mode=mode)
    (o1, i1), (o2, i2) = rust.reset(seed=9), sync.reset(seed=9)
    assert np.array_equal(o1, o2)
    _same_infos(i1, i2, "reset")
    ended = 0
    for step, (r1, r2) in enumerate(_lockstep(rust, sync, 1000, seed=4)):
        _same_infos(r1[4], r2[4], f"step {step}")
        ended += int((r1[2] | r1[3]).sum())
    assert ended >= 4 * n
