"""Ray RLlib PPO on tlc/Particle-v0 (guidance, as configs/particle-guidance.toml) with 2 env
runners on a local Ray cluster.

    examples/python/run.sh rllib_particle [--iterations 100]

On one machine, ``ray.init()`` starts a local cluster. To train on several machines, start
Ray on each (``ray start --head`` on the first, ``ray start --address=HEAD_IP:6379`` on the
others, with this package installed in the same environment everywhere), run this script on
any of them with ``RAY_ADDRESS=auto`` (or ``--address auto``) and raise ``--env-runners``: each
runner builds its own ParticleEnv from the keyword arguments (environments and artifacts
pickle, so a spec or artifact can be passed in ``env_config``).

The settings are tlc's PpoConfig (Table 1, as sb3_particle.py maps them), with RLlib's defaults
that differ from it turned off: separate policy and value networks (RLlib shares the layers by
default), ReLU (RLlib: tanh), a state-independent log-std (RLlib: a network output), no KL
penalty (RLlib: kl_coeff 0.2) and no clip on the value loss (RLlib: 10, which on the paper's
reward, whose trap step pays -3001, would stop the value network from learning the returns).
"""

from __future__ import annotations

import argparse
import os
import time

import ray
from ray.rllib.algorithms.ppo import PPOConfig
from ray.tune.registry import register_env

from tlc.envs import ParticleEnv

ENV_KW = dict(guidance=True, one_hot=False, reward="paper", gamma=0.98, horizon=150)


def make_env(config):
    return ParticleEnv(**{**ENV_KW, **dict(config)})


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--iterations", type=int, default=100)
    ap.add_argument("--env-runners", type=int, default=2)
    ap.add_argument("--flat", action="store_true")
    ap.add_argument("--address", default=os.environ.get("RAY_ADDRESS"))
    args = ap.parse_args()
    t0 = time.time()
    ray.init(address=args.address, num_cpus=None if args.address else 2)
    register_env("tlc_particle", make_env)
    config = (
        PPOConfig()
        .environment("tlc_particle", env_config={"flat": args.flat})
        .env_runners(num_env_runners=args.env_runners, num_envs_per_env_runner=1)
        .training(
            lr=1e-4, gamma=0.98, lambda_=0.98, clip_param=0.2, vf_loss_coeff=0.1,
            entropy_coeff=0.14, grad_clip=0.5, train_batch_size_per_learner=1500,
            minibatch_size=64, num_epochs=10, use_kl_loss=False, vf_clip_param=float("inf"),
        )
        .rl_module(
            model_config={
                "fcnet_hiddens": [300, 200, 100],
                "fcnet_activation": "relu",
                "vf_share_layers": False,
                "free_log_std": True,
            }
        )
    )
    algo = config.build_algo()
    for i in range(args.iterations):
        result = algo.train()
    module = algo.get_module()
    import torch

    env = make_env({"flat": args.flat})
    wins = 0
    for k in range(50):
        obs, _ = env.reset(seed=10_000 + k)
        while True:
            out = module.forward_inference({"obs": torch.as_tensor(obs[None])})
            mean = out["action_dist_inputs"][0, :2].detach().numpy()
            obs, _, term, trunc, info = env.step(mean)
            if term or trunc:
                wins += int(info["success"])
                break
    print(f"RLlib PPO ({args.env_runners} env runners), tlc/Particle-v0: success {wins / 50:.2f} "
          f"over 50 deterministic episodes after {args.iterations} iterations, {time.time() - t0:.0f} s")
    ray.shutdown()


if __name__ == "__main__":
    main()
