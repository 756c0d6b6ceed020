"""Controllers for the clue-gym five-zone environment.

Every agent answers SB3's ``PolicyPredictor`` call,
``predict(observation, state=None, episode_start=None, deterministic=True) -> (action, state)``,
for one observation ``(obs_dim,)`` or a batch ``(n_envs, obs_dim)``. Agents read observations only
through :mod:`envs.layout`; the registry of agent names lives in :mod:`clue_gym.agents_registry`.
"""

from agents.rule_based import DefaultSchedule, SinergymRBC

__all__ = ["DefaultSchedule", "SinergymRBC"]
