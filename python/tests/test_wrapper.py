"""The wrapper: the same numbers as `tlc train --trace-rewards` on the same actions (grid,
hierarchical and flat, every reward), over a grid written here in Python and over tlc/Grid-v0;
and a Python environment written here, wrapped and stepped."""

from __future__ import annotations

import json
import pickle
from typing import Any, Dict, List, Optional

import gymnasium
import numpy as np
import pytest
from gymnasium import spaces

import tlc
import tlc.gym
from conftest import FIXTURES, run_cli

REWARDS = ["paper", "potential", "acceptance", "progress"]
SIZE = 9


class PyGrid(gymnasium.Env):
    """The grid of SPEC 8.1 written in Python (not tlc's): obs (x, y) as float64."""

    def __init__(self, size: int = SIZE) -> None:
        self.size = size
        self.observation_space = spaces.Box(0.0, size - 1.0, (2,), dtype=np.float64)
        self.action_space = spaces.Discrete(5)
        self.cell = (0, 0)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        if options and "cell" in options:
            self.cell = tuple(options["cell"])
        else:
            self.cell = (int(self.np_random.integers(self.size)), int(self.np_random.integers(self.size)))
        return np.array(self.cell, dtype=np.float64), {}

    def step(self, action):
        x, y = self.cell
        dx, dy = {0: (0, 0), 1: (-1, 0), 2: (1, 0), 3: (0, 1), 4: (0, -1)}[int(action)]
        if 0 <= x + dx < self.size and 0 <= y + dy < self.size:
            self.cell = (x + dx, y + dy)
        return np.array(self.cell, dtype=np.float64), 0.0, False, False, {}


def train_trace(tmp_path, flat: bool, reward: str) -> List[List[dict]]:
    """Runs `tlc train --trace-rewards` on the paper's grid task; the steps by episode."""
    fsa = tmp_path / "fsa.json"
    tlc.compile(str(FIXTURES / "specs/grid.tl"), flat=flat).save(fsa)
    config = tmp_path / "run.toml"
    config.write_text(
        # w, the learning rate and Q's start the paper's (the wrapper's w; not the grid defaults)
        f'seed = 3\neval_episodes = 1\n[mdp]\nreward = "{reward}"\nw = 0.2\n'
        "[q]\nupdates = 2500\nlog_every = 500\nepsilon_steps = 2500\nlearning_rate = 0.03\n"
        "initial = 0.0\n[plot]\ntrajectories = 1\n"
    )
    trace = tmp_path / "steps.jsonl"
    run_cli(["train", "--env", "grid", "--fsa", str(fsa), "--config", str(config),
             "--out", str(tmp_path / "run"), "--trace-rewards", str(trace)])
    episodes: Dict[int, List[dict]] = {}
    for line in trace.read_text().splitlines():
        step = json.loads(line)
        episodes.setdefault(step["episode"], []).append(step)
    return [episodes[k] for k in sorted(episodes)]


def starts(first: dict) -> List[tuple]:
    """The cells the first step of an episode may have started from (a blocked move stays)."""
    x, y = first["cell"]
    a = first["action"]
    back = {0: (x, y), 1: (x + 1, y), 2: (x - 1, y), 3: (x, y - 1), 4: (x, y + 1)}[a]
    blocked = {0: False, 1: x == 0, 2: x == SIZE - 1, 3: y == SIZE - 1, 4: y == 0}[a]
    out = [back] if 0 <= back[0] < SIZE and 0 <= back[1] < SIZE and a != 0 else []
    if blocked or a == 0:
        out.append((x, y))
    return out


def replay(env: gymnasium.Env, steps: List[dict], start: tuple) -> Optional[str]:
    """Steps `env` through an episode of the trace from `start`; the first difference, or None."""
    obs, info = env.reset(options={"cell": start})
    if info["states"] != steps[0]["states_before"]:
        return f"reset: states {info['states']} != {steps[0]['states_before']}"
    for s in steps:
        obs, reward, terminated, truncated, info = env.step(s["action"])
        got = {
            "cell": [int(obs[0]), int(obs[1])],
            "states_before": info["states_before"],
            "states": info["states"],
            "root_edge": list(info["root_edge"]),
            "sparse": info["sparse"],
            "dense": info["dense"],
            "reward": reward,
            "literal": info["literal"],
            "terminated": terminated,
            "truncated": truncated,
        }
        want = {k: s[k] for k in got}
        if got != want:
            return f"step {s['step']}: {got} != {want}"
    return None


@pytest.mark.parametrize("reward", REWARDS)
@pytest.mark.parametrize("flat", [False, True], ids=["hierarchical", "flat"])
def test_wrapper_and_grid_env_equal_trace_rewards(tmp_path, flat, reward):
    episodes = train_trace(tmp_path, flat, reward)
    assert len(episodes) > 5
    art = tlc.Artifact.load(tmp_path / "fsa.json")
    wrapped = tlc.gym.TemporalLogicWrapper(
        PyGrid(), art, variables={"x": 0, "y": 1}, reward=reward, gamma=0.99, horizon=100
    )
    grid = gymnasium.make("tlc/Grid-v0", artifact=art, reward=reward).unwrapped
    seen = set()
    for steps in episodes:
        for env in (wrapped, grid):
            errors = [replay(env, steps, s) for s in starts(steps[0])]
            assert None in errors, f"episode {steps[0]['episode']}: {errors}"
        seen.update(s["literal"] for s in steps)
        seen.add(("end", steps[-1]["terminated"], steps[-1]["truncated"]))
    # the trace exercised more than one literal and both ends of an episode
    assert len([x for x in seen if isinstance(x, str)]) >= 2


class Line(gymnasium.Env):
    """A 1-D walk written here: obs (position, 0.5), actions 0 left, 1 stay, 2 right."""

    def __init__(self) -> None:
        self.observation_space = spaces.Box(-10.0, 10.0, (2,), dtype=np.float32)
        self.action_space = spaces.Discrete(3)
        self.p = 0.0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.p = 0.0
        return np.array([self.p, 0.5], dtype=np.float32), {"reset": True}

    def step(self, action):
        self.p = float(np.clip(self.p + (int(action) - 1), -10, 10))
        return np.array([self.p, 0.5], dtype=np.float32), -1.0, False, self.p == 10.0, {"p": self.p}


LINE_SPEC = """
var p;
pred L = p < -2;
pred R = p > 2;
task left = F L;
task right = F R;
task main = F (left & F right);
"""


@pytest.mark.filterwarnings("ignore:.*is different from the unwrapped version")
def test_a_python_env_wrapped_and_stepped():
    art = tlc.compile(LINE_SPEC, name="line.tl")
    env = tlc.gym.TemporalLogicWrapper(Line(), art, variables={"p": 0})
    assert env.task_names == ["left", "right", "main"]
    sizes = env.automaton_sizes
    assert env.observation_space.shape == (2 + sum(sizes),)
    assert env.observation_space.dtype == np.float32
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.float32 and obs in env.observation_space
    assert info["reset"] and info["states"] == env.automaton_states
    total, steps = 0.0, 0
    for a in [0, 0, 0, 2, 2, 2, 2, 2, 2]:
        obs, r, term, trunc, info = env.step(a)
        assert obs in env.observation_space
        assert info["env_reward"] == -1.0 and "p" in info
        assert r == info["sparse"] + info["dense"]
        total += r
        steps += 1
        if term:
            break
    assert term and info["success"] and steps == 9
    # equation 11 at the first step: the root waits on `left` (p < -2): w · ρ = 0.2 · (−2 − p')
    env.reset()
    _, r, _, _, info = env.step(0)
    assert info["literal"] == "L" and r == pytest.approx(0.2 * (-2 - -1.0))
    # the flat spec over the same world: equation 7, ρ itself
    flat = tlc.gym.TemporalLogicWrapper(Line(), tlc.compile(LINE_SPEC, flat=True), variables=["p", None],
                                        one_hot=False)
    obs, _ = flat.reset()
    assert obs.shape == (3,)
    _, r, _, _, info = flat.step(0)
    assert r == pytest.approx(-2 - -1.0) and info["sparse"] == 0.0
    gymnasium.utils.env_checker.check_env(env, skip_render_check=True)


def test_callable_variables_guidance_and_dict_observations():
    art = tlc.compile(LINE_SPEC)

    env = tlc.gym.TemporalLogicWrapper(Line(), art, variables=first_component, guidance=True)
    obs, _ = env.reset()
    # obs: 2 of the env, the one-hot states, ρ and ∂ρ/∂p
    assert obs.shape == (2 + sum(env.automaton_sizes) + 2,)
    assert obs[-2] == pytest.approx(-2.0)  # ρ(p < -2) at p = 0
    assert obs[-1] == pytest.approx(-1.0, abs=1e-6)  # its derivative in p
    assert pickle.loads(pickle.dumps(env)).reset()[0].tolist() == obs.tolist()

    class Discrete(gymnasium.Env):
        observation_space = spaces.Discrete(21)
        action_space = spaces.Discrete(3)

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.s = 10
            return self.s, {}

        def step(self, a):
            self.s = int(np.clip(self.s + int(a) - 1, 0, 20))
            return self.s, 0.0, False, False, {}

    d = tlc.gym.TemporalLogicWrapper(Discrete(), art, variables=lambda s: [s - 10])
    obs, info = d.reset()
    assert set(obs) == {"observation", "automaton"} and obs["observation"] == 10
    assert obs in d.observation_space
    first = info["states"]
    for _ in range(3):  # to s = 7, p = -3: `left` is done
        obs, r, term, _, info = d.step(0)
    assert obs in d.observation_space and obs["observation"] == 7
    assert info["states"] != first and info["states_before"] == first and not term
    with pytest.raises(tlc.UsageError):
        tlc.gym.TemporalLogicWrapper(Discrete(), art, variables={"p": 0})
    with pytest.raises(tlc.UsageError):
        tlc.gym.TemporalLogicWrapper(Line(), art, variables={"q": 0})


def first_component(obs):
    return [obs[0]]


def test_wrapper_pickles_and_steps_the_same():
    art = tlc.compile(LINE_SPEC)
    env = tlc.gym.TemporalLogicWrapper(Line(), art, variables={"p": 0}, reward="potential")
    clone = pickle.loads(pickle.dumps(env))
    a, _ = env.reset()
    b, _ = clone.reset()
    assert a.tolist() == b.tolist()
    for action in [0, 0, 2, 2, 2, 2]:
        ra = env.step(action)
        rb = clone.step(action)
        assert ra[0].tolist() == rb[0].tolist() and ra[1:4] == rb[1:4] and ra[4] == rb[4]


def test_unpickled_wrapper_refuses_step_before_reset():
    """Issue 27 row 8: an unpickled wrapper's automata start again while the environment
    inside goes on, so it must be reset; a step before that is refused, the inner env
    untouched."""
    import copy

    art = tlc.compile(LINE_SPEC)
    env = tlc.gym.TemporalLogicWrapper(Line(), art, variables={"p": 0})
    with pytest.raises(tlc.UsageError, match=r"step\(\) before reset\(\)"):
        env.step(2)
    env.reset()
    for action in [0, 0, 0]:
        env.step(action)
    for clone in [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]:
        assert clone.env.unwrapped.p == -3.0, "the inner env goes on"
        with pytest.raises(tlc.UsageError, match="unpickled or copied wrapper must be reset"):
            clone.step(2)
        assert clone.env.unwrapped.p == -3.0, "the refused step did not reach the inner env"
        obs, _ = clone.reset()
        assert obs[0] == 0.0
        clone.step(2)
    # the original goes on undisturbed
    _, _, _, _, info = env.step(1)
    assert info["states"] == info["states_before"]
    # the monitor itself refuses too
    monitor = tlc._tlc.Monitor(art, ["p", "c"])
    with pytest.raises(tlc.UsageError, match="before reset"):
        monitor.step(np.zeros(2), {})


class Rising(gymnasium.Env):
    """x grows by 0.1 a step; from `nan_at` on, the observation is NaN (a simulator blow-up)."""

    def __init__(self, nan_at: Optional[int] = None) -> None:
        self.observation_space = spaces.Box(-np.inf, np.inf, (1,), dtype=np.float64)
        self.action_space = spaces.Discrete(1)
        self.nan_at = nan_at
        self.t = 0

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        self.t = 0
        return np.array([0.0]), {}

    def step(self, action):
        self.t += 1
        x = np.nan if self.nan_at is not None and self.t >= self.nan_at else 0.1 * self.t
        return np.array([x]), 0.0, False, False, {}


@pytest.mark.parametrize("reward", REWARDS)
def test_a_nan_observation_is_an_error_or_a_failure_never_a_reward(reward):
    """Issue 26, row 2: a NaN step once paid +100 (`F (x > 1.5)`) or counted as success
    (`F !(x < 5)`)."""
    for spec in ["var x; task main = F (x > 1.5);", "var x; task main = F !(x < 5);"]:
        env = tlc.gym.TemporalLogicWrapper(Rising(nan_at=3), spec, variables={"x": 0}, reward=reward)
        env.reset(seed=0)
        env.step(0)
        env.step(0)
        with pytest.raises(tlc.TraceError, match=r"`x` is NaN at step 3"):
            env.step(0)
        failing = tlc.gym.TemporalLogicWrapper(
            Rising(nan_at=3), spec, variables={"x": 0}, reward=reward, on_non_finite="fail"
        )
        failing.reset(seed=0)
        rewards = [failing.step(0)[1] for _ in range(2)]
        _, r, terminated, _, info = failing.step(0)
        assert terminated and not info["success"]
        assert r < min(rewards) and r < -1.0, (r, rewards)
    with pytest.raises(tlc.UsageError, match="on_non_finite"):
        tlc.gym.TemporalLogicWrapper(Rising(), spec, variables={"x": 0}, on_non_finite="ignore")


@pytest.mark.parametrize("reward", REWARDS)
def test_every_step_is_bounded_whatever_the_horizon(reward):
    """Issue 26, row 3: the trap paid -1.8e21 with the defaults (no horizon: 2^64 steps).
    Now the bound is R·min(horizon, 1/(1 - gamma)) + 1, and a TimeLimit is the horizon."""
    spec = "var x; task main = !(x > 0.15) U (x > 0.5);"
    for horizon in [None, 500, 10**9]:
        env = tlc.gym.TemporalLogicWrapper(Rising(), spec, variables={"x": 0}, reward=reward, horizon=horizon)
        env.reset(seed=0)
        worst = 0.0
        for _ in range(10):
            _, r, terminated, truncated, _ = env.step(0)
            worst = min(worst, r)
            if terminated or truncated:
                break
        assert terminated, "x passes 0.15 before 0.5: the trap ends the episode"
        # flat, rho_max 100, gamma 0.99: at most 100 * 100 + 1
        assert -(100 * 100 + 1) - 1e-6 <= worst < -1.0, (horizon, worst)
    if "tlc-test/Rising-v0" not in gymnasium.registry:
        gymnasium.register("tlc-test/Rising-v0", entry_point=Rising, max_episode_steps=7)
    # the TimeLimit is the horizon: the trap outweighs at most 7 steps
    env = tlc.gym.TemporalLogicWrapper(gymnasium.make("tlc-test/Rising-v0"), spec, variables={"x": 0})
    env.reset(seed=0)
    rewards = [env.step(0)[1], env.step(0)[1]]
    assert rewards[1] == -(100 * 7 + 1), rewards


class Drift(gymnasium.Env):
    """x moves by the continuous action; obs (x, x)."""

    def __init__(self) -> None:
        self.observation_space = spaces.Box(-np.inf, np.inf, (2,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        self.x = 0.0

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        self.x = 0.0
        return np.array([self.x, self.x]), {}

    def step(self, action):
        self.x += float(action[0])
        return np.array([self.x, self.x]), 0.0, False, False, {}


def _as_dict(obs):
    return {"b": obs[1], "a": obs[0]}


def _as_list(obs):
    return [obs[0], obs[1]]


def _without_b(obs):
    return {"a": obs[0]}


def test_variables_mistakes_are_named():
    """Issue 26, rows 10 and 12: two vars at one index said "no observation `a`", a callable
    returning a dict was a raw TypeError, a NaN action was taken silently."""
    spec = "var a, b; task main = F (a > 2 & b > 2);"
    with pytest.raises(tlc.UsageError, match="vars `a` and `b` both at index 0"):
        tlc.gym.TemporalLogicWrapper(Drift(), spec, variables={"a": 0, "b": 0})
    by_dict = tlc.gym.TemporalLogicWrapper(Drift(), spec, variables=_as_dict, reward="potential")
    by_list = tlc.gym.TemporalLogicWrapper(Drift(), spec, variables=_as_list, reward="potential")
    for env in (by_dict, by_list):
        env.reset(seed=0)
    steps = [(by_dict.step(np.array([0.5], np.float32)), by_list.step(np.array([0.5], np.float32))) for _ in range(6)]
    for d, l in steps:
        assert np.array_equal(d[0], l[0]) and d[1:4] == l[1:4]
    assert steps[-1][0][2] and steps[-1][0][4]["success"], "x = 3 > 2: accepted"
    missing = tlc.gym.TemporalLogicWrapper(Drift(), spec, variables=_without_b)
    with pytest.raises(tlc.UsageError, match="a dict without `b`"):
        missing.reset(seed=0)
    env = tlc.gym.TemporalLogicWrapper(Drift(), spec, variables={"a": 0, "b": 1})
    env.reset(seed=0)
    for bad in [np.array([np.nan], np.float32), np.array([np.inf], np.float32)]:
        with pytest.raises(tlc.UsageError, match="not finite"):
            env.step(bad)
    assert env.env.unwrapped.x == 0.0, "the inner env never saw the action"


def test_an_env_stepped_before_reset_raises():
    """Issue 26, row 4: stepping before reset (or a copy mid-episode) reported success."""
    import copy

    with pytest.raises(tlc.UsageError, match="before reset"):
        tlc.envs.ParticleEnv().step(np.zeros(2))
    with pytest.raises(tlc.UsageError, match="before reset"):
        tlc.envs.GridEnv().step(0)
    env = tlc.envs.ParticleEnv()
    env.reset(seed=1)
    env.step(np.zeros(2))
    with pytest.raises(tlc.UsageError, match="before reset"):
        copy.deepcopy(env).step(np.zeros(2))
    with pytest.raises(tlc.UsageError, match="not finite"):
        env.step(np.array([np.nan, 0.0]))
    vec = tlc.gym.make_vec("tlc/Particle-v0", num_envs=4)
    with pytest.raises(tlc.UsageError, match="before reset"):
        vec.step(np.zeros((4, 2)))
    vec.reset(seed=0)
    for bad in [np.zeros((2, 4)), np.zeros(8)]:
        with pytest.raises(tlc.UsageError, match="shape"):
            vec.step(bad)
    with pytest.raises(tlc.UsageError, match="not finite"):
        vec.step(np.full((4, 2), np.nan))
    with pytest.raises(tlc.UsageError, match="num_envs"):
        tlc.gym.make_vec("tlc/Particle-v0", num_envs=-1)


GYM_TASKS = [
    # discrete actions
    ("CartPole-v1", "var x, th; task main = (abs(th) < 0.2) U (x > 0.5);", {"x": 0, "th": 2}),
    # continuous actions
    ("MountainCarContinuous-v0", "var pos, vel; task main = F (pos > 0.45);", {"pos": 0, "vel": 1}),
    # a TimeLimit of 200 (the horizon the wrapper reads), a trap
    ("Pendulum-v1", "var c, s; task main = !(s > 0.9) U (c > 0.95);", {"c": 0, "s": 1}),
]


@pytest.mark.parametrize("name,spec,variables", GYM_TASKS, ids=[t[0] for t in GYM_TASKS])
def test_gymnasium_check_env_and_make_of_the_spec(name, spec, variables):
    """Issue 27, row 1: check_env crashed and gymnasium.make(wrapped.spec) failed (the wrapper
    did not record its constructor's arguments)."""
    from gymnasium.utils.env_checker import check_env

    env = tlc.gym.TemporalLogicWrapper(gymnasium.make(name), spec, variables=variables, reward="potential")
    with pytest.warns(UserWarning, match="different from the unwrapped"):
        check_env(env, skip_render_check=True)
    again = gymnasium.make(env.spec)
    assert again.spec.additional_wrappers[-1].name == "TemporalLogicWrapper"
    assert again.observation_space == env.observation_space
    for seed in [0, 1]:
        a, b = env.reset(seed=seed), again.reset(seed=seed)
        assert np.array_equal(a[0], b[0])
        env.action_space.seed(seed)
        for _ in range(60):
            action = env.action_space.sample()
            x, y = env.step(action), again.step(action)
            assert np.array_equal(x[0], y[0]) and x[1:4] == y[1:4], (seed, x[1:4], y[1:4])
            if x[2] or x[3]:
                break


def test_acrobot_tip_height_in_the_spec_language():
    """Issue 27, row 10: the Acrobot tip height, once a Python callable, written in the spec
    language over the observation (examples/python/acrobot_task.py), equals Gymnasium's own
    `-cos(θ1) - cos(θ1 + θ2)` computed from the env's state."""
    import sys

    sys.path.insert(0, str(FIXTURES.parent / "examples" / "python"))
    import acrobot_task

    env = tlc.gym.TemporalLogicWrapper(
        gymnasium.make("Acrobot-v1"), acrobot_task.HIGH, variables=acrobot_task.VARIABLES
    )
    obs, _ = env.reset(seed=3)
    env.action_space.seed(3)
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        theta1, theta2 = env.unwrapped.state[0], env.unwrapped.state[1]
        height = -np.cos(theta1) - np.cos(theta2 + theta1)
        got = tlc.check(env.artifact, obs[None, :6].astype(np.float64)).robustness
        assert got == pytest.approx(height - 1.0, abs=1e-6), (got, height)
        if terminated or truncated:
            obs, _ = env.reset()
    for name, spec in acrobot_task.TASKS.items():
        assert tlc.compile(spec).tasks == ["main"], name


@pytest.mark.parametrize("reward", REWARDS)
def test_a_predicate_that_is_not_a_number_is_an_error_or_a_failure(reward):
    """A finite observation can still make a predicate NaN (`sqrt` of a negative): read as
    false, `F !(sqrt(0.25 - x) >= 0)` was paid as success at x = 0.3."""
    spec = "var x; task main = F !(sqrt(0.25 - x) >= 0);"
    env = tlc.gym.TemporalLogicWrapper(Rising(), spec, variables={"x": 0}, reward=reward)
    env.reset(seed=0)
    assert not any(env.step(0)[2] for _ in range(2))
    with pytest.raises(tlc.TraceError, match=r"predicate `sqrt\(0.25 - x\) >= 0` is not a number at step 3"):
        env.step(0)
    failing = tlc.gym.TemporalLogicWrapper(
        Rising(), spec, variables={"x": 0}, reward=reward, on_non_finite="fail"
    )
    failing.reset(seed=0)
    failing.step(0), failing.step(0)
    _, r, terminated, _, info = failing.step(0)
    assert terminated and not info["success"] and r < -1.0, (r, info)
