"""clue-gym: the benchmark and reference implementation of CLUE for building HVAC control.

``import clue_gym`` registers ``CLUE-5Zone-<City>-v0`` for Pittsburgh, Tucson and NewYork (and
``CLUE-5Zone-<City>-EnergyPlus-v0``, the same building in EnergyPlus itself, which needs the
``energyplus`` extra to make): it
imports :mod:`envs`, whose import registers them (:mod:`envs.registration`, re-exported here and
by :mod:`clue_gym.registration`). ``gymnasium.make("clue_gym:CLUE-5Zone-Pittsburgh-v0")`` and
``gymnasium.make("envs:CLUE-5Zone-Pittsburgh-v0")`` import the package for you.
"""

from clue_gym._version import __version__
from clue_gym.registration import CITY_OF_ID, ENERGYPLUS_IDS, ENV_IDS, PERIODS, register_envs

__all__ = ["CITY_OF_ID", "ENERGYPLUS_IDS", "ENV_IDS", "PERIODS", "__version__", "register_envs"]
