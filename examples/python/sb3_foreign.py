"""The wrapper around an environment tlc did not write (Gymnasium's MountainCar-v0), trained
with Stable-Baselines3 PPO.

    examples/python/run.sh sb3_foreign [--steps 1000000]

The task over MountainCar's observation (position, velocity): first swing back past -0.9, then
reach the flag at 0.45 — hierarchical, two sub-tasks. The wrapper pays the paper's reward
(SPEC 7, equation 11) instead of MountainCar's -1 per step, appends the guidance (ρ of the
dense term and its gradient) to the observation, and ends the episode when the task is done;
success is counted over 50 deterministic episodes. (With reward="potential" and no guidance,
PPO learned nothing here: success 0.00 after 2·10^5 or 10^6 steps.)

PPO's settings are RL Zoo's for MountainCar-v0 (16 environments, 16 steps each per update,
4 epochs, GAE lambda 0.98, no entropy bonus, observations and rewards normalised by
VecNormalize, 10^6 steps). Result on this machine: success 0.24 after 10^6 steps (265 s on
one core), and the same after 2·10^4, 5·10^5 and 2·10^6: PPO settles early on a policy that
reaches the flag from some starting positions and not from others, and does not improve it.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tlc
import tlc.gym
from mountaincar_task import SPEC



def make(artifact_json: str):
    env = gymnasium.make("MountainCar-v0")
    return tlc.gym.TemporalLogicWrapper(
        env, tlc.Artifact.from_json(artifact_json), variables={"pos": 0, "vel": 1},
        reward="paper", guidance=True, gamma=0.99,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=1_000_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    t0 = time.time()
    art = tlc.compile(SPEC, name="mountaincar.tl")
    envs = make_vec_env(make, n_envs=16, seed=args.seed, env_kwargs=dict(artifact_json=art.to_json()))
    envs = VecNormalize(envs, gamma=0.99)
    model = PPO("MlpPolicy", envs, n_steps=16, batch_size=64, n_epochs=4, gae_lambda=0.98,
                gamma=0.99, ent_coef=0.0, seed=args.seed, device="cpu", verbose=0)
    model.learn(total_timesteps=args.steps)
    # the evaluation reads observations normalised with the training statistics, kept fixed
    evaluation = VecNormalize(DummyVecEnv([lambda: make(art.to_json())]), training=False,
                              norm_reward=False)
    evaluation.obs_rms = envs.obs_rms
    wins = 0
    for k in range(50):
        evaluation.seed(1000 + k)
        obs = evaluation.reset()
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, done, infos = evaluation.step(action)
            if done[0]:
                wins += int(infos[0].get("success", False))
                break
    print(f"SB3 PPO, MountainCar-v0 + TemporalLogicWrapper: success {wins / 50:.2f} over 50 "
          f"deterministic episodes after {args.steps} steps, {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
