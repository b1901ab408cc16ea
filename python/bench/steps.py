"""Steps per second of tlc's environments from Python, and the wrapper's overhead.

    python bench/steps.py [--steps N]

Prints one table: tlc/Particle-v0 as a single env, as a gymnasium SyncVectorEnv of 16 copies,
as tlc's Rust vector env of 16 (and of 256, whose cost per sub-step approaches the Rust step's own),
the first and the third again with guidance,
and the µs per step of a bare Python environment, the same with an identity gymnasium.Wrapper,
and with TemporalLogicWrapper (the difference is the wrapper's overhead). Every environment is
warmed up for WARMUP steps first, and each rate is the best of REPEATS runs. The action is constant (the particle ends at a wall), so
episodes end at the horizon, 150 steps, and every vector env resets one in 150 sub-steps.
"""

from __future__ import annotations

import argparse
import platform
import time

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import SyncVectorEnv

import tlc
import tlc.gym
from tlc.envs import ParticleEnv


#: Each rate is the best of this many timed runs (the machine is shared: the best run is the
#: one least disturbed).
REPEATS = 5


def best(run, repeats: int = REPEATS) -> float:
    """The shortest of `repeats` timings of `run()`."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        run()
        times.append(time.perf_counter() - t)
    return min(times)


def rate_single(env, steps: int) -> float:
    env.reset(seed=0)
    action = np.array([0.3, -0.2], dtype=np.float32)

    def run(k=steps):
        for _ in range(k):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()

    run(WARMUP)
    return steps / best(run)


#: Steps (per environment) before timing: each augmented MDP computes the dense guard of an
#: automaton-state tuple the first time it meets it, and keeps it.
WARMUP = 3000


def rate_vector(env, steps: int) -> float:
    env.reset(seed=0)
    n = env.num_envs
    actions = np.tile(np.array([0.3, -0.2], dtype=np.float32), (n, 1))

    def run(k=steps):
        for _ in range(k):
            env.step(actions)

    run(WARMUP)
    return steps * n / best(run)


class Walk(gymnasium.Env):
    """A bare Python environment: a 1-D walk with a float32 Box observation."""

    def __init__(self) -> None:
        self.observation_space = spaces.Box(-1e9, 1e9, (2,), dtype=np.float32)
        self.action_space = spaces.Discrete(3)
        self.p = 0.0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.p = 0.0
        return np.array([self.p, 0.0], dtype=np.float32), {}

    def step(self, action):
        self.p += action - 1
        return np.array([self.p, 0.0], dtype=np.float32), 0.0, False, False, {}


WALK_SPEC = "var p; pred L = p < -1000000; pred R = p > 1000000; task main = F (L & F R);"


def us_per_step(env, steps: int) -> float:
    env.reset(seed=0)

    def run():
        for i in range(steps):
            env.step(i % 3)

    return best(run) / steps * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=10000)
    args = ap.parse_args()
    s = args.steps
    rows = []
    rows.append(("tlc/Particle-v0, single env", rate_single(ParticleEnv(), s)))
    sync = SyncVectorEnv([lambda: ParticleEnv() for _ in range(16)])
    rows.append(("SyncVectorEnv of 16 tlc/Particle-v0", rate_vector(sync, max(s // 16, 200))))
    rust16 = tlc.gym.make_vec("tlc/Particle-v0", num_envs=16)
    rows.append(("tlc Rust vector env, 16", rate_vector(rust16, max(s // 4, 500))))
    rust256 = tlc.gym.make_vec("tlc/Particle-v0", num_envs=256)
    rows.append(("tlc Rust vector env, 256", rate_vector(rust256, max(s // 64, 100))))
    sync_g = SyncVectorEnv([lambda: ParticleEnv(guidance=True) for _ in range(16)])
    rows.append(("SyncVectorEnv of 16, guidance", rate_vector(sync_g, max(s // 16, 200))))
    rust16_g = tlc.gym.make_vec("tlc/Particle-v0", num_envs=16, guidance=True)
    rows.append(("tlc Rust vector env, 16, guidance", rate_vector(rust16_g, max(s // 4, 500))))
    print(f"# {platform.python_implementation()} {platform.python_version()}, "
          f"gymnasium {gymnasium.__version__}, numpy {np.__version__}, tlc {tlc.__version__}")
    print(f"{'environment':44} {'steps/s':>12}")
    for name, r in rows:
        print(f"{name:44} {r:12,.0f}")
    ratio = rows[2][1] / rows[1][1]
    print(f"{'Rust vector env 16 / SyncVectorEnv 16':44} {ratio:11.1f}x")
    print(f"{'the same, guidance':44} {rows[5][1] / rows[4][1]:11.1f}x")
    print(f"{'per sub-step of the 256 env (≈ the Rust step)':44} {1e6 / rows[3][1]:9.2f} µs")
    print()
    art = tlc.compile(WALK_SPEC)
    bare = us_per_step(Walk(), s * 5)
    ident = us_per_step(gymnasium.Wrapper(Walk()), s * 5)
    wrapped = us_per_step(tlc.gym.TemporalLogicWrapper(Walk(), art, variables={"p": 0}), s * 5)
    print(f"{'per step (1-D walk, 3 automata)':44} {'µs/step':>12}")
    print(f"{'bare Python env':44} {bare:12.2f}")
    print(f"{'identity gymnasium.Wrapper':44} {ident:12.2f}")
    print(f"{'TemporalLogicWrapper':44} {wrapped:12.2f}")
    print(f"{'wrapper overhead over the bare env':44} {wrapped - bare:12.2f}")


if __name__ == "__main__":
    main()
