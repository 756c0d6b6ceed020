"""The clue-gym env inside Gymnasium's wrappers: :func:`unwrap_five_zone`.

``gymnasium.make`` returns the :class:`~envs.FiveZoneEnv` under wrappers (order enforcing,
passive checker, time limit), typed as a plain ``gymnasium.Env``. The harness and the dataset
collector read the building's attributes (``step_hours``, ``floor_area_m2``, ``n_steps``,
``layout``, ``world``, ...) from ``env.unwrapped``; this accessor checks that it is a
``FiveZoneEnv`` and returns it typed as one, so a foreign env fails with one clear line instead
of an ``AttributeError`` deep inside a run.
"""

from __future__ import annotations

import gymnasium as gym

from envs.five_zone_env import FiveZoneEnv

__all__ = ["unwrap_five_zone"]


def unwrap_five_zone(env: gym.Env) -> FiveZoneEnv:
    """``env.unwrapped``, checked to be a :class:`~envs.FiveZoneEnv`.

    Args:
        env: a ``FiveZoneEnv``, possibly wrapped (what ``gymnasium.make`` returns).

    Raises:
        TypeError: ``env`` is not a Gymnasium env, or does not wrap a ``FiveZoneEnv``.
    """
    base = env.unwrapped if isinstance(env, gym.Env) else env
    if not isinstance(base, FiveZoneEnv):
        raise TypeError(
            f"expected a clue-gym FiveZoneEnv (possibly wrapped), got {type(base).__name__}; "
            f"make one with gymnasium.make('CLUE-5Zone-<City>-v0') after `import envs`"
        )
    return base
