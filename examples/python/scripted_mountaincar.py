"""The wrapper on MountainCar-v0 (not tlc's) driven by a scripted policy: no learning, no
torch; a check that the task of sb3_foreign.py is reachable and what the wrapper reports.

    python examples/python/scripted_mountaincar.py [--task energy|position]   # any venv with tlc

The policy pushes along the velocity (energy pumping). Over 50 episodes it prints the success
rate, the mean episode length, the mean return of the wrapper's reward, and one episode's
high-level steps (the root's edges).
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np

import tlc
import tlc.gym
from mountaincar_task import TASKS


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--task", choices=sorted(TASKS), default="energy")
    args = ap.parse_args()
    spec, variables = TASKS[args.task]
    art = tlc.compile(spec, name="mountaincar.tl")
    env = tlc.gym.TemporalLogicWrapper(
        gymnasium.make("MountainCar-v0"), art, variables=variables,
        reward="potential", gamma=0.99, w=1.0,
    )
    wins, lengths, returns, edges = 0, [], [], []
    for k in range(50):
        obs, info = env.reset(seed=k)
        total, steps = 0.0, 0
        while True:
            action = 2 if obs[1] >= 0 else 0
            obs, r, term, trunc, info = env.step(action)
            total += r
            steps += 1
            if k == 0 and info["root_edge"][0] != info["root_edge"][1]:
                edges.append((steps, tuple(info["root_edge"]), info["states"]))
            if term or trunc:
                wins += int(info["success"])
                break
        lengths.append(steps)
        returns.append(total)
    print(f"scripted policy, MountainCar-v0 + TemporalLogicWrapper (task {args.task}, "
          f"{' → '.join(env.task_names)}): "
          f"success {wins / 50:.2f} over 50 episodes, length {np.mean(lengths):.1f}, "
          f"return {np.mean(returns):.3f}")
    print("episode 0, the root's edges (step, edge, automaton states):", edges)


if __name__ == "__main__":
    main()
