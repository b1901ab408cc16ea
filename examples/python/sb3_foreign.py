"""The wrapper around an environment tlc did not write (Gymnasium's MountainCar-v0), trained
with Stable-Baselines3 PPO.

    examples/python/run.sh sb3_foreign [--steps 200000]

The task over MountainCar's observation (position, velocity): first swing back past -0.9, then
reach the flag at 0.45 — hierarchical, two sub-tasks. The wrapper pays the potential-based
shaping of SPEC 7 (reward="potential") instead of MountainCar's -1 per step and ends the
episode when the task is done; success is counted over 50 deterministic episodes.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

import tlc
import tlc.gym
from mountaincar_task import SPEC



def make(artifact_json: str):
    env = gymnasium.make("MountainCar-v0")
    return tlc.gym.TemporalLogicWrapper(
        env, tlc.Artifact.from_json(artifact_json), variables={"pos": 0, "vel": 1},
        reward="potential", gamma=0.99, w=1.0,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    t0 = time.time()
    art = tlc.compile(SPEC, name="mountaincar.tl")
    envs = make_vec_env(make, n_envs=8, seed=args.seed, env_kwargs=dict(artifact_json=art.to_json()))
    model = PPO("MlpPolicy", envs, n_steps=256, batch_size=256, gamma=0.99, ent_coef=0.01,
                seed=args.seed, device="cpu", verbose=0)
    model.learn(total_timesteps=args.steps)
    env = make(art.to_json())
    wins = 0
    for k in range(50):
        obs, _ = env.reset(seed=1000 + k)
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, term, trunc, info = env.step(action)
            if term or trunc:
                wins += int(info.get("success", False))
                break
    print(f"SB3 PPO, MountainCar-v0 + TemporalLogicWrapper: success {wins / 50:.2f} over 50 "
          f"deterministic episodes after {args.steps} steps, {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
