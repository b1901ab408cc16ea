"""Steps per second of tlc/Particle-v0 as Stable-Baselines3 sees it: SB3's DummyVecEnv of
``gymnasium.make("tlc/Particle-v0")`` (through SB3's ``make_vec_env``, a Monitor on each)
against ``tlc.sb3.make_vec_env`` (the Rust vector env), with and without guidance.

    python bench/sb3_steps.py [--envs 10] [--steps 3000] [--ppo 15000]

Needs stable-baselines3 (and torch). Env rows: ``VecEnv.step`` on random actions in [-1, 1]
(drawn beforehand), sub-environment steps per second, best of 3 runs after a warm-up. PPO rows
(``--ppo N``, 0 to skip): the fps of ``PPO.learn(N)`` with sb3_particle.py's settings, the
learner's cost included (torch on the CPU).
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
from stable_baselines3.common.env_util import make_vec_env

import tlc.gym  # noqa: F401
import tlc.sb3


def make(kind: str, n: int, guidance: bool):
    kw = dict(guidance=guidance)
    if kind == "dummy":
        return make_vec_env("tlc/Particle-v0", n_envs=n, seed=0, env_kwargs=kw)
    return tlc.sb3.make_vec_env("tlc/Particle-v0", n_envs=n, seed=0, env_kwargs=kw)


def env_rate(kind: str, n: int, guidance: bool, steps: int) -> float:
    env = make(kind, n, guidance)
    env.reset()
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    for a in actions[:200]:
        env.step(a)
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        for a in actions:
            env.step(a)
        best = min(best, time.perf_counter() - t)
    env.close()
    return steps * n / best


def ppo_rate(kind: str, n: int, guidance: bool, steps: int) -> float:
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    env = make(kind, n, guidance)
    model = PPO("MlpPolicy", env, n_steps=150, batch_size=60, n_epochs=10, learning_rate=1e-4,
                policy_kwargs=dict(net_arch=dict(pi=[300, 200, 100], vf=[300, 200, 100]),
                                   activation_fn=torch.nn.ReLU), seed=0, device="cpu")
    t = time.perf_counter()
    model.learn(steps)
    return steps / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--envs", type=int, default=10)
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--ppo", type=int, default=15000)
    args = ap.parse_args()
    print(f"| what | guidance | SB3 DummyVecEnv ({args.envs}) | tlc.sb3 ({args.envs}) | ratio |")
    print("| --- | --- | --- | --- | --- |")
    for guidance in (False, True):
        d = env_rate("dummy", args.envs, guidance, args.steps)
        r = env_rate("tlc", args.envs, guidance, args.steps)
        print(f"| env steps/s | {guidance} | {d:,.0f} | {r:,.0f} | {r / d:.1f}× |", flush=True)
    if args.ppo:
        for guidance in (False, True):
            d = ppo_rate("dummy", args.envs, guidance, args.ppo)
            r = ppo_rate("tlc", args.envs, guidance, args.ppo)
            print(f"| PPO fps | {guidance} | {d:,.0f} | {r:,.0f} | {r / d:.2f}× |", flush=True)


if __name__ == "__main__":
    main()
