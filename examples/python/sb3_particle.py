"""Stable-Baselines3 PPO on tlc/Particle-v0 with the settings of configs/particle-guidance.toml.

    examples/python/run.sh sb3_particle [--flat] [--iterations 100] [--seed 0] [--dummy]

The config is the paper's Table 1 (tlc's PpoConfig defaults) plus guidance: the observation
carries ρ of the reward's dense term and its gradient. Mapped onto SB3's PPO: 10 episodes of
150 steps per iteration (n_steps = 150 in each of 10 environments), minibatch 60 (Table 1's 64
does not divide the rollout of 1500 steps, and SB3 warns of the truncated last minibatch on
every run; 60 makes 25 equal minibatches), 10 epochs,
learning rate 1e-4, γ = λ = 0.98, clip 0.2, value coefficient 0.1, entropy coefficient 0.14,
gradient norm 0.5, separate policy and value networks 300-200-100 with ReLU (tlc's networks;
SB3's MlpPolicy defaults to tanh), integer automaton encoding, the paper's reward (γ 0.98). Reports success over 50 deterministic episodes.

The 10 environments are ``tlc.sb3.make_vec_env``'s: SB3's VecEnv over the Rust vector env,
all 10 stepped in one call; ``--dummy`` takes SB3's own ``make_vec_env`` (a DummyVecEnv of
ParticleEnv, one Python call per environment and step) instead.
"""

from __future__ import annotations

import argparse
import time

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import tlc.gym  # noqa: F401  (registers tlc/Particle-v0)
import tlc.sb3
from tlc.envs import ParticleEnv

ENV_KW = dict(guidance=True, one_hot=False, reward="paper", gamma=0.98, horizon=150)


def evaluate(model, flat: bool, episodes: int = 50, seed: int = 10_000) -> float:
    env = ParticleEnv(flat=flat, **ENV_KW)
    wins = 0
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, term, trunc, info = env.step(action)
            if term or trunc:
                wins += int(info["success"])
                break
    return wins / episodes


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--flat", action="store_true")
    ap.add_argument("--iterations", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--dummy", action="store_true", help="SB3's DummyVecEnv of ParticleEnv")
    args = ap.parse_args()
    t0 = time.time()
    env_kwargs = dict(flat=args.flat, **ENV_KW)
    if args.dummy:
        envs = make_vec_env(ParticleEnv, n_envs=10, seed=args.seed, env_kwargs=env_kwargs)
    else:
        envs = tlc.sb3.make_vec_env("tlc/Particle-v0", n_envs=10, seed=args.seed, env_kwargs=env_kwargs)
    model = PPO(
        "MlpPolicy",
        envs,
        n_steps=150,
        batch_size=60,  # divides n_steps * n_envs = 1500 (64 would leave a minibatch of 28)
        n_epochs=10,
        learning_rate=1e-4,
        gamma=0.98,
        gae_lambda=0.98,
        clip_range=0.2,
        vf_coef=0.1,
        ent_coef=0.14,
        max_grad_norm=0.5,
        policy_kwargs=dict(
            net_arch=dict(pi=[300, 200, 100], vf=[300, 200, 100]), activation_fn=torch.nn.ReLU
        ),
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    model.learn(total_timesteps=args.iterations * 1500)
    success = evaluate(model, args.flat)
    kind = "flat" if args.flat else "hierarchical"
    print(f"SB3 PPO, tlc/Particle-v0 ({kind}, guidance): success {success:.2f} over 50 "
          f"deterministic episodes after {args.iterations} iterations, {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
