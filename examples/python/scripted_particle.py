"""tlc/Particle-v0 through the Rust vector env, driven by a scripted controller that reads
the guidance observation: no learning, no torch; a check of the world, the automata and the
guidance (ρ of the reward's dense term and its gradient) end to end.

    python examples/python/scripted_particle.py [--flat]   # in any venv with ./python installed

The controller pushes along the gradient of ρ with respect to (px, py), which points at the
sub-region the automata need next, and brakes with the velocity. It prints the success rate
and mean length over the first 50 episodes of 16 sub-environments.
"""

from __future__ import annotations

import argparse

import numpy as np

import tlc.gym


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--flat", action="store_true")
    args = ap.parse_args()
    n = 16
    env = tlc.gym.make_vec("tlc/Particle-v0", num_envs=n, flat=args.flat, guidance=True, one_hot=False)
    g = 18 + len(env.automaton_sizes) + 1  # ∂ρ/∂px, ∂ρ/∂py
    obs, _ = env.reset(seed=0)
    done_prev = np.zeros(n, dtype=bool)
    lengths, wins, steps = [], 0, np.zeros(n, dtype=int)
    while len(lengths) < 50:
        grad = obs[:, g:g + 2]
        norm = np.linalg.norm(grad, axis=1, keepdims=True) + 1e-9
        action = np.clip(2.0 * grad / norm - 1.5 * obs[:, 2:4], -1, 1)
        obs, _, term, trunc, info = env.step(action)
        steps += ~done_prev
        for i in np.flatnonzero(term | trunc):
            if len(lengths) < 50:
                lengths.append(int(steps[i]))
                wins += int(info["success"][i])
            steps[i] = 0
        done_prev = term | trunc
    kind = "flat" if args.flat else "hierarchical"
    print(f"scripted controller, tlc/Particle-v0 ({kind}, Rust vector env of {n}): success "
          f"{wins / 50:.2f} over 50 episodes, mean length {np.mean(lengths):.1f} of 150")


if __name__ == "__main__":
    main()
