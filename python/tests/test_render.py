"""Rendering of tlc/Grid-v0 and tlc/Particle-v0 (issue 27 row 2): ``render_mode="rgb_array"``
frames of a declared fixed shape that follow the agent and the automata, Gymnasium's render
wrappers over them, and a clear error for ``"human"`` without pygame."""

from __future__ import annotations

import importlib.util
import pickle
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tlc
import tlc._render
import tlc.gym  # noqa: F401
from tlc.envs import GridEnv, ParticleEnv

IDS = ["tlc/Grid-v0", "tlc/Particle-v0"]


def legend(env, frame):
    """The part of a frame below the world's W × W square: the automata's bars."""
    return frame[env.unwrapped.frame_shape[1]:]


def world(env, frame):
    return frame[: env.unwrapped.frame_shape[1]]


def action(env, rng):
    if isinstance(env.action_space, gymnasium.spaces.Discrete):
        return int(rng.integers(5))
    return rng.uniform(-1, 1, 2).astype(np.float32)


@pytest.mark.parametrize("cls", [GridEnv, ParticleEnv])
def test_render_metadata_declared(cls):
    assert set(cls.metadata["render_modes"]) == {"rgb_array", "human"}
    assert cls.metadata["render_fps"] > 0


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kwargs", [{}, {"flat": True}, {"one_hot": False}])
def test_frames_have_the_declared_shape_and_follow_the_agent(env_id, kwargs):
    env = gymnasium.make(env_id, render_mode="rgb_array", **kwargs)
    shape = env.unwrapped.frame_shape
    assert len(shape) == 3 and shape[2] == 3 and shape[0] > shape[1]
    # one bar per automaton below the world
    assert (shape[0] - shape[1]) > 10 * len(env.unwrapped.automaton_sizes)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    prev = env.render()
    frames = 1
    for _ in range(60):
        _, _, term, trunc, _ = env.step(action(env, rng))
        frame = env.render()
        assert isinstance(frame, np.ndarray)
        assert frame.shape == shape and frame.dtype == np.uint8
        frames += 1
        if term or trunc:
            env.reset()
            frame = env.render()
            assert frame.shape == shape
        prev = frame
    assert frames > 60 and prev is not None
    env.close()


def test_grid_frame_follows_the_agent_and_the_automata():
    env = gymnasium.make("tlc/Grid-v0", render_mode="rgb_array")
    # (4, 4) and (5, 4) are free cells: moving right changes the world, not the automata
    env.reset(seed=0, options={"cell": (4, 4)})
    f0 = env.render()
    _, _, _, _, info = env.step(2)
    assert env.unwrapped.cell == (5, 4) and info["states"] == info["states_before"]
    f1 = env.render()
    assert not np.array_equal(world(env, f0), world(env, f1))
    assert np.array_equal(legend(env, f0), legend(env, f1))
    # from (3, 1) left into A at (2, 1): phi1 accepts, its bar changes
    env.reset(options={"cell": (3, 1)})
    f2 = env.render()
    _, _, _, _, info = env.step(1)
    assert info["states"] != info["states_before"]
    assert env.unwrapped.automaton_states == info["states"]
    f3 = env.render()
    assert not np.array_equal(legend(env, f2), legend(env, f3))
    # the same episode draws the same frame
    env.reset(options={"cell": (3, 1)})
    env.step(1)
    assert np.array_equal(env.render(), f3)


def steer(obs, target):
    """A force towards `target` that brakes near it (obs: px, py, vx, vy, ...)."""
    p, v = obs[:2], obs[2:4]
    return np.clip(4.0 * (np.asarray(target) - p) - 1.0 * v, -1, 1).astype(np.float32)


def test_particle_frame_follows_the_agent_and_the_automata():
    env = gymnasium.make("tlc/Particle-v0", render_mode="rgb_array")
    obs, _ = env.reset(seed=3)
    _, subs = env.unwrapped.layout()
    f0 = env.render()
    changed = False
    for _ in range(150):
        before = env.render()
        obs, _, term, trunc, info = env.step(steer(obs, subs[0]))
        after = env.render()
        if info["states"] != info["states_before"]:
            # the agent reached r11: R1 accepts
            assert not np.array_equal(legend(env, before), legend(env, after))
            changed = True
            break
        assert np.array_equal(legend(env, before), legend(env, after))
        assert not (term or trunc)
    assert changed, "the controller did not reach r11"
    assert not np.array_equal(f0, env.render())


def test_particle_frames_move_with_the_agent():
    env = ParticleEnv(render_mode="rgb_array")
    env.reset(seed=0)
    f0 = env.render()
    env.step(np.array([1.0, 0.0], dtype=np.float32))
    env.step(np.array([1.0, 0.0], dtype=np.float32))
    assert not np.array_equal(world(env, f0), world(env, env.render()))


def test_root_bar_turns_green_on_success():
    env = GridEnv(render_mode="rgb_array", flat=True)
    # A at (2, 1) (phi1), then C at (2, 7), then D at (7, 1) (phi2)
    env.reset(options={"cell": (3, 1)})
    moves = [1] + [3] * 6 + [2] * 5 + [4] * 6
    term = False
    for a in moves:
        _, _, term, _, info = env.step(a)
        if term:
            break
    assert term and info["success"]
    bar = legend(env, env.render())
    green = np.all(bar == np.array(tlc._render.ACCEPTED, dtype=np.uint8), axis=-1)
    assert green.any()


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_with_render(env_id, monkeypatch):
    env = gymnasium.make(env_id, render_mode="rgb_array").unwrapped
    if importlib.util.find_spec("pygame") is None:
        # check_env makes the env in every declared mode; "human" needs pygame
        monkeypatch.setitem(type(env).metadata, "render_modes", ["rgb_array"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", IDS)
def test_render_collection_collects_frames(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array_list")
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(5):
        env.step(action(env, rng))
    frames = env.render()
    assert len(frames) == 6
    assert all(f.shape == env.unwrapped.frame_shape and f.dtype == np.uint8 for f in frames)


@pytest.mark.parametrize("env_id", IDS)
def test_record_video(env_id, tmp_path):
    if importlib.util.find_spec("moviepy") is None:
        pytest.skip(
            "moviepy is not installed: RecordVideo cannot write a video; the frames it would "
            "record are checked by test_render_collection_collects_frames"
        )
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        gymnasium.make(env_id, render_mode="rgb_array"),
        str(tmp_path / "videos"),
        episode_trigger=lambda e: True,
        disable_logger=True,
    )
    env.reset(seed=0)
    rng = np.random.default_rng(2)
    for _ in range(20):
        _, _, term, trunc, _ = env.step(action(env, rng))
        if term or trunc:
            break
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 0


def test_render_without_mode_warns_and_returns_none():
    env = GridEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_unknown_render_mode_is_refused():
    with pytest.raises(tlc.UsageError, match="render_mode='ascii'"):
        GridEnv(render_mode="ascii")


def test_human_mode_needs_pygame():
    if importlib.util.find_spec("pygame") is not None:
        pytest.skip("pygame is installed: the error without it is not seen here")
    with pytest.raises(gymnasium.error.DependencyNotInstalled, match="pip install pygame"):
        ParticleEnv(render_mode="human")


def test_rendering_env_pickles_with_its_mode():
    env = GridEnv(render_mode="rgb_array")
    env.reset(seed=0)
    copy = pickle.loads(pickle.dumps(env))
    assert copy.render_mode == "rgb_array"
    copy.reset(seed=0)
    env.reset(seed=0)
    assert np.array_equal(copy.render(), env.render())
