"""tlc.sb3 (issue 27 row 3): the Rust vector environment as a Stable-Baselines3 VecEnv with
SB3's same-step autoreset. The Rust half (``ParticleVec.step_same``) is tested without SB3;
the VecEnv itself only where SB3 is installed (it is optional, and not in CI's venv)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import tlc
import tlc.gym
import tlc.sb3
from tlc.envs import ParticleEnv

HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def reference_episodes(seed, actions, horizon, **kw):
    """What a ParticleEnv seeded `seed` gives for `actions`, reset (its generator going on)
    when an episode ends: per step (obs after reset or step, reward, terminated, truncated,
    last obs of an ended episode or None)."""
    env = ParticleEnv(horizon=horizon, **kw)
    obs, _ = env.reset(seed=seed)
    first = obs
    out = []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        last = None
        if term or trunc:
            last = obs
            obs, _ = env.reset()
        out.append((obs, r, term, trunc, last))
    return first, out


@pytest.mark.parametrize("kw", [{}, {"guidance": True, "one_hot": False}])
def test_step_same_resets_in_the_same_step(kw):
    n, horizon, steps = 3, 12, 40
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    vec = tlc.gym.ParticleVectorEnv(n, horizon=horizon, **kw)
    obs = vec.reset(seed=5)[0]
    refs = [reference_episodes(5 + i, actions[:, i], horizon, **kw) for i in range(n)]
    for i in range(n):
        assert np.array_equal(obs[i], refs[i][0])
    ended = 0
    for t in range(steps):
        obs, rew, term, trunc, _, last = vec._vec.step_same(actions[t])
        assert last.shape == obs.shape and last.dtype == np.float32
        for i in range(n):
            r_obs, r_rew, r_term, r_trunc, r_last = refs[i][1][t]
            assert np.array_equal(obs[i], r_obs)
            assert rew[i] == r_rew and term[i] == r_term and trunc[i] == r_trunc
            if r_last is None:
                assert not (term[i] or trunc[i]) and not last[i].any()
            else:
                ended += 1
                assert np.array_equal(last[i], r_last)
    assert ended >= 3 * n, "every sub-environment ended episodes at the horizon"


def test_make_vec_env_refuses_other_envs_and_bad_sizes():
    with pytest.raises(tlc.UsageError, match="CartPole"):
        tlc.sb3.make_vec_env("CartPole-v1")
    with pytest.raises(tlc.UsageError, match="n_envs"):
        tlc.sb3.make_vec_env(n_envs=0)


@pytest.mark.skipif(HAVE_SB3, reason="stable_baselines3 is installed")
def test_without_sb3_the_error_says_what_to_install():
    with pytest.raises(ImportError, match="pip install stable-baselines3"):
        tlc.sb3.make_vec_env(n_envs=2)


sb3 = pytest.mark.skipif(not HAVE_SB3, reason="stable_baselines3 is not installed (optional)")


@sb3
def test_vec_env_follows_sb3_conventions():
    from stable_baselines3.common.vec_env import VecEnv

    n, horizon, steps = 3, 12, 40
    env = tlc.sb3.make_vec_env(n_envs=n, seed=7, env_kwargs=dict(horizon=horizon))
    assert isinstance(env, VecEnv) and env.num_envs == n
    assert env.observation_space == ParticleEnv().observation_space
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    refs = [reference_episodes(7 + i, actions[:, i], horizon) for i in range(n)]
    obs = env.reset()
    for i in range(n):
        assert np.array_equal(obs[i], refs[i][0])
    episodes = 0
    for t in range(steps):
        obs, rew, dones, infos = env.step(actions[t])
        assert rew.dtype == np.float32 and dones.dtype == bool and len(infos) == n
        for i in range(n):
            r_obs, r_rew, r_term, r_trunc, r_last = refs[i][1][t]
            assert np.array_equal(obs[i], r_obs)
            assert rew[i] == np.float32(r_rew)
            assert dones[i] == (r_term or r_trunc)
            if dones[i]:
                episodes += 1
                assert np.array_equal(infos[i]["terminal_observation"], r_last)
                assert infos[i]["TimeLimit.truncated"] == (r_trunc and not r_term)
                assert infos[i]["episode"]["l"] <= horizon
                assert "is_success" in infos[i]
            else:
                assert "terminal_observation" not in infos[i]
    assert episodes >= 3 * n
    assert env.get_attr("render_mode") == [None] * n
    env.close()


@sb3
def test_ppo_learns_a_few_steps_on_it():
    from stable_baselines3 import PPO

    env = tlc.sb3.make_vec_env(n_envs=4, seed=0, env_kwargs=dict(guidance=True))
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (4, 2)
