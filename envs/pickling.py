"""Envs pickle by their constructor arguments and generator state, and rebuild their world when unpickled.

An env holds a pybullet client and C libraries' structs (ctypes), which do not
pickle. What defines it does: the arguments it was made with and the state of
its episode generator. So ``pickle.dumps(env)`` stores those, and
``pickle.loads`` builds the env anew (a fresh world, the firmware at power-on)
and restores the generator: the copy's next ``reset()`` without a seed draws
what the original's would have, and ``reset(seed=s)`` gives the same episode
as the original's. An episode under way is not carried over: the copy needs a
reset before it steps, as a new env does. This is what vector envs that send
envs to worker processes need (SB3's ``SubprocVecEnv``, Gymnasium's
``AsyncVectorEnv``, supersuit's ``concat_vec_envs_v1``).

Pickle is a transport between processes here; nothing the project loads from
a file is unpickled.
"""

from __future__ import annotations

from typing import Any

import numpy as np


class ConstructorArguments:
    """Mixin: the env keeps the arguments it was made with and pickles as :func:`rebuild` of them.

    The env's ``__init__`` calls :meth:`_remember` first; an ``__init__`` wrapping another (a bound task's)
    remembers its own arguments, which the inner call then leaves alone.
    """

    _constructor: tuple[tuple[Any, ...], dict[str, Any]] | None = None

    def _remember(self, args: tuple[Any, ...], kwargs: dict[str, Any]) -> None:
        if self._constructor is None:
            self._constructor = (args, dict(kwargs))

    def _generator_state(self) -> dict[str, Any] | None:
        generator = getattr(self, "_np_random", None)
        return None if generator is None else generator.bit_generator.state

    def _restore_generator(self, state: dict[str, Any]) -> None:
        generator = np.random.Generator(getattr(np.random, state["bit_generator"])())
        generator.bit_generator.state = state
        self._np_random = generator

    def __reduce__(self) -> tuple[Any, ...]:
        args, kwargs = self._constructor or ((), {})
        spec = getattr(self, "_spec", None)  # the spec gym.make gave, if any
        return rebuild, (type(self), args, kwargs, self._generator_state()), ({"_spec": spec} if spec is not None else None)


def rebuild(env_class: type, args: tuple[Any, ...], kwargs: dict[str, Any], generator_state: dict[str, Any] | None) -> Any:
    """A new ``env_class(*args, **kwargs)`` with its episode generator in ``generator_state`` (None: unseeded)."""
    env = env_class(*args, **kwargs)
    if generator_state is not None:
        env._restore_generator(generator_state)
    return env
