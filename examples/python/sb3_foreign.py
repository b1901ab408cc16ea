"""The wrapper around an environment tlc did not write (Gymnasium's MountainCar-v0), trained
with Stable-Baselines3 PPO.

    examples/python/run.sh sb3_foreign [--steps 100000] [--seed 0]
    examples/python/run.sh sb3_foreign --task position --reward paper   # the first version: 0.24

The task (mountaincar_task.SPEC), hierarchical with two sub-tasks: first pump the car's
mechanical energy up to what it takes to swing back past -0.9 (``sin(3 * pos) / 3 + vel ^ 2 /
(2 * g) > e_back``, in the spec language over the observation), then reach the flag at 0.45.
The wrapper pays SPEC 7's potential-based reward (the sparse 1 per high-level step plus
γ·Φ(s') − Φ(s), Φ = w·ρ of the dense term, w = 0.2) instead of MountainCar's -1 per step, appends
the guidance (ρ of the dense term and its gradient) to the observation, and ends the episode
when the task is done; success is counted over 50 deterministic episodes (reset seeds 1000 to
1049). PPO's settings are RL Zoo's for MountainCar-v0 (16 environments, 16 steps each per
update, batch 64, 4 epochs, GAE lambda 0.98, γ 0.99, no entropy bonus, observations and
rewards normalised by VecNormalize), 10^5 steps.

Results on this machine (2 cores shared, load about 3, one thread, 10^5 steps; measured when
the energy was a third var computed by a Python callable, so that the guidance had a third
gradient component, since written in the spec language and not measured again): success 1.00
for seeds 0 to 4, 25 to 35 s each, imports and evaluation included. Seed 0: 0.70 after 2·10^4
steps (8 s), 1.00 after 5·10^4 (14 s) and 5·10^5 (105 s), and 1.00 with ``--no-guidance``.

Why the first version (``--task position``, the swing sub-task ``pos < -0.9``) stopped at 0.24:
its dense terms are position distances. With the paper's reward (equation 11) PPO learns "push
left until past -0.9, then push right", which reaches -0.9 only from the starting positions
above about -0.45 (a quarter of MountainCar's uniform start in [-0.6, -0.4]): 0.24, after
2·10^4 steps as after 2·10^6. That policy is what this reward asks for: at γ = 0.99 its
discounted return (-4.65 on the 50 evaluation starts, episodes not cut at 200 steps) beats
energy pumping (-8.41), which succeeds from every start, because every step pays
w·ρ < 0 and the climb's ρ (pos − 0.45, about −1.35 at -0.9) is far below the swing's. The
potential-based reward ranks the pumping policy first (0.91 against 0.35), but its shaping,
γ·Φ(s') − Φ(s) with Φ = w·(−0.9 − pos), pays for moving left and charges for the push to the
right that pumping starts with, so PPO never finds the sparse reward: 0.00. With the energy as
the swing's dense term the shaping pays for every unit of energy the engine adds, which is
exactly what MountainCar needs. (With the energy task and the paper's reward: 0.00 too, the
policy pushes right throughout and its energy stays below e_back: every step there pays
w·(e − e_back), about −0.03, where a step of the climb would pay about −0.2.)
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import tlc
import tlc.gym
from mountaincar_task import TASKS


def make(artifact_json: str, task: str, reward: str, guidance: bool):
    env = gymnasium.make("MountainCar-v0")
    return tlc.gym.TemporalLogicWrapper(
        env, tlc.Artifact.from_json(artifact_json), variables=TASKS[task][1],
        reward=reward, guidance=guidance, gamma=0.99,
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--task", choices=sorted(TASKS), default="energy")
    ap.add_argument("--reward", choices=["paper", "potential", "acceptance", "progress"],
                    default="potential")
    ap.add_argument("--no-guidance", action="store_true",
                    help="no ρ and gradient in the observation")
    args = ap.parse_args()
    t0 = time.time()
    art = tlc.compile(TASKS[args.task][0], name="mountaincar.tl")
    kwargs = dict(artifact_json=art.to_json(), task=args.task, reward=args.reward,
                  guidance=not args.no_guidance)
    envs = make_vec_env(make, n_envs=16, seed=args.seed, env_kwargs=kwargs)
    envs = VecNormalize(envs, gamma=0.99)
    model = PPO("MlpPolicy", envs, n_steps=16, batch_size=64, n_epochs=4, gae_lambda=0.98,
                gamma=0.99, ent_coef=0.0, seed=args.seed, device="cpu", verbose=0)
    model.learn(total_timesteps=args.steps)
    # the evaluation reads observations normalised with the training statistics, kept fixed
    evaluation = VecNormalize(DummyVecEnv([lambda: make(**kwargs)]), training=False,
                              norm_reward=False)
    evaluation.obs_rms = envs.obs_rms
    wins, lengths = 0, []
    for k in range(50):
        evaluation.seed(1000 + k)
        obs = evaluation.reset()
        steps = 0
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, done, infos = evaluation.step(action)
            steps += 1
            if done[0]:
                wins += int(infos[0].get("success", False))
                lengths.append(steps)
                break
    print(f"SB3 PPO, MountainCar-v0 + TemporalLogicWrapper (task {args.task}, reward "
          f"{args.reward}{', no guidance' if args.no_guidance else ''}, seed {args.seed}): "
          f"success {wins / 50:.2f} over 50 deterministic episodes, mean length "
          f"{np.mean(lengths):.1f}, after {args.steps} steps, {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
