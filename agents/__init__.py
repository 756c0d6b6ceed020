"""Controllers for the clue-gym five-zone environment.

Every agent answers SB3's ``PolicyPredictor`` call,
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)``,
for one observation ``(obs_dim,)`` or a batch ``(n_envs, obs_dim)``. Agents read observations only
through :mod:`envs.layout`; the registry of agent names lives in :mod:`clue_gym.agents_registry`.
The contract they meet is :mod:`agents.protocol` (re-exported as :mod:`clue_gym.agent`); the GP
input features shared by the planning layer, CLUE and DE-MBRL are :mod:`agents.features`.
``agents`` imports ``envs`` only, never ``clue_gym`` or ``leaderboard``
(``tests/test_layering.py``).
"""

from agents.rule_based import DefaultSchedule, SinergymRBC

__all__ = ["DefaultSchedule", "SinergymRBC"]
