"""Stable-Baselines3 over the Rust vector environment: :func:`make_vec_env`.

Stable-Baselines3 is optional: it is imported when :func:`make_vec_env` is called, not when
this module is.

    from stable_baselines3 import PPO
    import tlc.sb3

    envs = tlc.sb3.make_vec_env(n_envs=10, seed=0, env_kwargs=dict(guidance=True))
    PPO("MlpPolicy", envs).learn(150_000)

The environment is SB3's ``VecEnv`` over ``tlc.gym.ParticleVectorEnv``'s Rust core: one call
steps every sub-environment, with the GIL released, where SB3's ``DummyVecEnv`` of
``gymnasium.make("tlc/Particle-v0")`` makes one Python call (and a ``Monitor``'s bookkeeping)
per sub-environment. It keeps SB3's conventions: ``reset()`` returns the observations alone;
``step`` returns (observations, rewards, dones, infos), ``dones`` terminated or truncated; a
sub-environment whose episode ends is reset in the same step, its row of the observations the
new episode's first, and its info holds ``terminal_observation`` (the episode's last),
``TimeLimit.truncated`` (truncated and not terminated), ``is_success`` (the root accepted; SB3
logs its rate) and ``episode`` (``{"r": return, "l": length, "t": seconds}``, as SB3's
``Monitor`` writes it, so that ``ep_rew_mean`` and ``ep_len_mean`` are logged).
"""

from __future__ import annotations

import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Type, Union

import numpy as np
import numpy.typing as npt

from . import _tlc

__all__ = ["make_vec_env"]

_CLASS: Optional[type] = None


def _vec_env_class() -> type:
    """The ``VecEnv`` subclass, defined once stable_baselines3 is imported."""
    global _CLASS
    if _CLASS is not None:
        return _CLASS
    try:
        from stable_baselines3.common.vec_env import (  # type: ignore[import-not-found, unused-ignore]
            VecEnv,
        )
    except ImportError as e:  # pragma: no cover - depends on what is installed
        raise ImportError(
            "tlc.sb3 needs Stable-Baselines3: pip install stable-baselines3"
        ) from e

    from .gym import ParticleVectorEnv

    class TlcParticleVecEnv(VecEnv):  # type: ignore[misc, unused-ignore]
        """``tlc/Particle-v0`` × ``num_envs`` as an SB3 ``VecEnv``, stepped in Rust."""

        def __init__(self, num_envs: int, **kwargs: Any) -> None:
            self._inner = ParticleVectorEnv(num_envs, **kwargs)
            self._vec = self._inner._vec
            self.render_mode = None
            super().__init__(
                num_envs,
                self._inner.single_observation_space,
                self._inner.single_action_space,
            )
            self._actions: Optional[npt.NDArray[Any]] = None
            self._returns = np.zeros(num_envs, dtype=np.float64)
            self._lengths = np.zeros(num_envs, dtype=np.int64)
            self._t0 = time.time()

        @property
        def artifact(self) -> Any:
            return self._inner.artifact

        @property
        def automaton_sizes(self) -> List[int]:
            return self._inner.automaton_sizes

        def reset(self) -> npt.NDArray[np.float32]:
            seeds = [None if s is None else int(s) for s in self._seeds]
            obs = self._vec.reset(seeds)
            self._reset_seeds()
            self.reset_infos: List[Dict[str, Any]] = [{} for _ in range(self.num_envs)]
            self._returns[:] = 0.0
            self._lengths[:] = 0
            return obs

        def step_async(self, actions: npt.NDArray[Any]) -> None:
            self._actions = actions

        def step_wait(self) -> Any:
            a = self._actions
            if not (isinstance(a, np.ndarray) and a.dtype in (np.float32, np.float64)):
                a = np.asarray(a, dtype=np.float64)
            if a.shape != (self.num_envs, 2):
                # one env's action unbatched is read as a batch of one; any other shape is a
                # mistake, not reshaped (issue 26 row 4)
                if not (self.num_envs == 1 and a.shape == (2,)):
                    raise _tlc.UsageError(
                        f"error: actions of shape {a.shape}, where the {self.num_envs} particle"
                        f" worlds take ({self.num_envs}, 2)"
                    )
                a = a.reshape(self.num_envs, 2)
            obs, rewards, terminated, truncated, success, last = self._vec.step_same(a)
            self._returns += rewards
            self._lengths += 1
            dones = terminated | truncated
            infos: List[Dict[str, Any]] = [{} for _ in range(self.num_envs)]
            for i in np.flatnonzero(dones):
                info = infos[i]
                info["terminal_observation"] = last[i]
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                info["is_success"] = bool(success[i])
                info["episode"] = {
                    "r": float(self._returns[i]),
                    "l": int(self._lengths[i]),
                    "t": round(time.time() - self._t0, 6),
                }
                self._returns[i] = 0.0
                self._lengths[i] = 0
            return obs, rewards.astype(np.float32), dones, infos

        def close(self) -> None:
            self._inner.close()

        def _indices(self, indices: Union[None, int, Iterable[int]]) -> List[int]:
            if indices is None:
                return list(range(self.num_envs))
            if isinstance(indices, int):
                return [indices]
            return list(indices)

        def get_attr(self, attr_name: str, indices: Any = None) -> List[Any]:
            """One value for every sub-environment: they share their settings."""
            if attr_name == "render_mode":
                value: Any = None
            else:
                value = getattr(self._inner, attr_name)
            return [value for _ in self._indices(indices)]

        def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
            raise AttributeError(
                f"cannot set `{attr_name}`: the sub-environments live in Rust; make a new one"
            )

        def env_method(
            self, method_name: str, *args: Any, indices: Any = None, **kwargs: Any
        ) -> List[Any]:
            raise AttributeError(
                f"cannot call `{method_name}` on a sub-environment: they live in Rust"
            )

        def env_is_wrapped(self, wrapper_class: Type[Any], indices: Any = None) -> List[bool]:
            # the episode statistics are in the infos already, as a Monitor would write them
            from stable_baselines3.common.monitor import (  # type: ignore[import-not-found, unused-ignore]
                Monitor,
            )

            wrapped = wrapper_class is Monitor
            return [wrapped for _ in self._indices(indices)]

        def get_images(self) -> Sequence[Optional[npt.NDArray[Any]]]:
            raise AttributeError("the Rust vector environment does not render")

    _CLASS = TlcParticleVecEnv
    return _CLASS


def make_vec_env(
    env_id: str = "tlc/Particle-v0",
    n_envs: int = 1,
    seed: Optional[int] = None,
    env_kwargs: Optional[Mapping[str, Any]] = None,
) -> Any:
    """SB3's ``VecEnv`` of ``n_envs`` copies of ``tlc/Particle-v0`` stepped in Rust, as
    ``stable_baselines3.common.env_util.make_vec_env(env_id, n_envs, seed, env_kwargs=...)``
    builds one (``env_kwargs`` are ``tlc.envs.ParticleEnv``'s keyword arguments but
    ``render_mode``). With ``seed``, sub-environment i's first episode is that of
    ``ParticleEnv`` reset with ``seed + i``, as with SB3's helper."""
    if env_id not in ("tlc/Particle-v0", "Particle-v0"):
        raise _tlc.UsageError(
            f"error: env_id={env_id!r}: tlc.sb3.make_vec_env steps tlc/Particle-v0 in Rust; "
            "for another environment use stable_baselines3.common.env_util.make_vec_env"
        )
    if not isinstance(n_envs, (int, np.integer)) or int(n_envs) < 1:
        raise _tlc.UsageError(f"error: n_envs={n_envs!r}: it must be a positive integer")
    kwargs = dict(env_kwargs or {})
    if kwargs.get("render_mode") is not None:
        raise _tlc.UsageError("error: the Rust vector environment does not render")
    kwargs.pop("render_mode", None)
    env = _vec_env_class()(int(n_envs), **kwargs)
    if seed is not None:
        env.seed(int(seed))
    return env
