"""The five-zone building simulated by EnergyPlus itself, behind the RC env's interface.

``gymnasium.make("CLUE-5Zone-Pittsburgh-EnergyPlus-v0", period="jan")`` (and Tucson, NewYork;
``weather=`` any EPW) is :class:`~envs.five_zone_env.FiveZoneEnv` with its plant replaced by
EnergyPlus 25.2 running the shipped ``5ZoneAutoDXVAV`` epJSON step by step
(:class:`envs.energyplus.cosim.CoSimulation`). Everything an agent sees is the RC env's: the
observation layout (calendar, weather and occupancy from the same EPW, the forecast), the
action space (per-zone or shared setpoints, clipped to [15, 30] °C, a heating setpoint above
the cooling one resolved to their midpoint), the reward of Eq. 2 and the ``info`` keys, each
computed by the same code (:func:`envs.kernel.checked_action`, :func:`envs.kernel.
resolve_setpoints`, :func:`envs.kernel.comfort_and_reward`, :class:`envs.step_io.StepInfo`).
Only the zone temperatures and the HVAC electricity come from EnergyPlus.

What differs from the RC env, and why:

* **Warm-up.** EnergyPlus runs its own warm-up days and then its year from Jan 1 under the
  building's schedule up to the period (its results depend on the run period); the RC env
  warms up ``warmup_days`` before the period from 20 °C. ``warmup_days`` only places the
  observation arrays here. A period must end by Dec 31 (EnergyPlus runs one calendar year).
* **No weather noise.** EnergyPlus reads the EPW itself; ``weather_noise=True`` is refused.
  ``forecast_noise`` (noise on the observation's forecast only) is the RC env's.
* **The building** is the shipped epJSON; ``building=`` (an RC data file) is refused.
* **``info``'s powers** come from EnergyPlus's meters: ``power_w`` and ``energy_kwh`` from
  ``Electricity:HVAC``; ``heating_power_w``, ``cooling_power_w`` and ``fan_power_w`` from
  ``Heating:Electricity``, ``Cooling:Electricity`` and ``Fans:Electricity``; each terminal's
  reheat from a custom meter on its coil, so that ``zone_power_w`` splits the power as the RC
  env does (:func:`envs.kernel.zone_power`), and ``ahu_heating_power_w`` is the heating less
  the reheat; ``zone_hvac_heat_w`` is EnergyPlus's zone air system sensible heating less
  cooling. The RC plant's internals (supply flow and temperature, the coil's latent load,
  humidity, ...) are not in ``info`` for either env.
* **No model to copy**: :meth:`building_model` (the oracle's) is refused; no native vector env.
* **Its world** is EnergyPlus's (:func:`energyplus_world`: the engine's version, the epJSON's
  and the EPW's bytes), never mixed with the RC world's results.

Each reset starts a new EnergyPlus run in its own temporary folder; :meth:`close` (and the next
reset) stops the previous one and removes its folder.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from envs import kernel
from envs.energyplus.cosim import CoSimulation, StepOutput
from envs.energyplus.runner import BUILDING_EPJSON, _engine_version
from envs.fingerprint import WORLD_VERSION, WorldFingerprint, file_sha256
from envs.five_zone_env import FiveZoneEnv
from envs.layout import N_ZONES
from envs.rules import STEP_HOURS, YEAR_STEPS
from envs.schema import CONSTANTS, RECORD
from envs.step_io import KERNEL_DTYPES, as_array, kernel_setpoints, non_finite_error

__all__ = ["COSIM_VERSION", "EnergyPlusFiveZoneEnv", "energyplus_world"]

COSIM_VERSION = 1
"""What the co-simulation exchanges with EnergyPlus (actuators, meters, warm-up); bump it by
hand when that changes, as ``KERNEL_VERSION`` for the RC world."""
_W_PER_KWH_STEP = 3.6e6 / (STEP_HOURS * 3600.0)
"""Mean power (W) of one kWh over a step."""
# Record offsets (numba freezes module-level ints).
_TEMP, _HSP, _CSP = (RECORD.offset(f) for f in ("temp", "hsp", "csp"))  # 5 columns each
_CONFLICTS, _ENERGY, _POWER = (RECORD.offset(f) for f in ("conflicts", "energy", "power"))
_HEAT, _AHU_HEAT, _COOL, _FAN = (RECORD.offset(f) for f in ("heat", "ahu_heat", "cool", "fan"))
_ZONE_POWER, _ZONE_ENERGY = RECORD.offset("zone_power"), RECORD.offset("zone_energy")
_Q_HVAC, _REWARD = RECORD.offset("q_hvac"), RECORD.offset("reward")


@njit(cache=True)
def _metered_record(rec, x, hsp, csp, conflicts, out_x, kwh, reheat_kwh, q_hvac, area):
    """Write a step's record row from EnergyPlus's readings (the reward's terms come after)
    and set the zone temperatures ``x``: ``kwh`` is (HVAC, heating, cooling, fans) kWh.

    One compiled call for what were ~17 numpy assignments a step (about six times faster
    here): the env's own work runs between EnergyPlus's steps, with their data in the caches,
    so every microsecond of it counts."""
    total = kwh[0] * _W_PER_KWH_STEP
    reheat_total = 0.0
    for z in range(N_ZONES):
        reheat_total += reheat_kwh[z]
    reheat_total *= _W_PER_KWH_STEP
    shared = total - reheat_total  # all but the terminals' reheat, as the RC plant's
    for z in range(N_ZONES):
        x[z] = rec[_TEMP + z] = out_x[z]
        rec[_HSP + z], rec[_CSP + z], rec[_Q_HVAC + z] = hsp[z], csp[z], q_hvac[z]
        power = kernel.zone_power(reheat_kwh[z] * _W_PER_KWH_STEP, area[z], shared)
        rec[_ZONE_POWER + z] = power
        rec[_ZONE_ENERGY + z] = power / _W_PER_KWH_STEP
    rec[_CONFLICTS] = conflicts
    rec[_ENERGY] = kwh[0]
    rec[_POWER] = total
    heat = rec[_HEAT] = kwh[1] * _W_PER_KWH_STEP
    rec[_AHU_HEAT] = heat - reheat_total  # the air handler's coil
    rec[_COOL] = kwh[2] * _W_PER_KWH_STEP
    rec[_FAN] = kwh[3] * _W_PER_KWH_STEP


def energyplus_world(
    city: str = "Pittsburgh", *, weather: str | os.PathLike[str] | None = None
) -> WorldFingerprint:
    """The world of ``EnergyPlusFiveZoneEnv(city, weather=)``: EnergyPlus's ``major.minor``,
    :data:`COSIM_VERSION`, and the sha256 of the shipped epJSON and of the EPW."""
    epw = _weather_file(city, weather)
    engine = f"energyplus {_engine_version()}"
    building, weather_sha = file_sha256(BUILDING_EPJSON, "building"), file_sha256(epw, "weather")
    parts = {
        "engine": engine,
        "world_version": WORLD_VERSION,
        "cosim_version": COSIM_VERSION,
        "building": building,
        "weather": weather_sha,
    }
    digest = hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()
    return WorldFingerprint(
        WORLD_VERSION, COSIM_VERSION, building, "", weather_sha, digest, engine=engine
    )


def _weather_file(city: str, weather: str | os.PathLike[str] | None) -> Path:
    if weather is not None:
        return Path(weather)
    from envs.weather import city_epw

    return city_epw(city)


class EnergyPlusFiveZoneEnv(FiveZoneEnv):
    """:class:`~envs.five_zone_env.FiveZoneEnv`'s building, observations, actions and reward,
    simulated by EnergyPlus step by step (see the module docstring for what differs).

    Takes the RC env's arguments; ``weather_noise`` must stay False and ``building`` None.

    Raises:
        ImportError: EnergyPlus's Python API is missing (install the ``energyplus`` extra).
        ValueError: weather noise, an RC building file, or a period past Dec 31.
    """

    def __init__(self, city: str = "Pittsburgh", **kwargs: Any) -> None:
        from envs.energyplus.cosim import cosimulation_available

        if not cosimulation_available():
            raise ImportError(
                "the EnergyPlus env needs EnergyPlus's Python API; install the optional extra: "
                "pip install 'clue-gym[energyplus]'"
            )
        if kwargs.get("weather_noise"):
            raise ValueError(
                "weather_noise=True: EnergyPlus reads its weather from the EPW itself, so the "
                "EnergyPlus env has no weather noise; drop it (forecast_noise works)"
            )
        if kwargs.get("building") is not None:
            raise ValueError(
                f"building={kwargs['building']!r}: the EnergyPlus env runs the shipped "
                "5ZoneAutoDXVAV epJSON; an RC building file applies to CLUE-5Zone-<City>-v0"
            )
        super().__init__(city, **kwargs)
        if self.start + self.n_steps > YEAR_STEPS:
            raise ValueError(
                f"period {self.period_label!r} runs past Dec 31; EnergyPlus simulates one "
                "calendar year: choose a period that ends by Dec 31"
            )
        self.weather_file = _weather_file(self.city, kwargs.get("weather"))
        self.world = energyplus_world(self.city, weather=kwargs.get("weather"))
        self._cosim: CoSimulation | None = None
        self._act = np.empty(2 * N_ZONES)
        self._hsp, self._csp = np.empty(N_ZONES), np.empty(N_ZONES)
        self._x = np.empty(N_ZONES)
        self._kwh = np.empty(4)  # a step's HVAC, heating, cooling and fans kWh
        #: the zones' floor-area fractions, which split the shared plant's power among them
        self._area = CONSTANTS.get(self.plant.consts, "area").copy()

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super(FiveZoneEnv, self).reset(seed=seed)  # gymnasium's: np_random from the seed
        self._close_run()
        self._build_episode()
        self._cosim = CoSimulation(self.weather_file, start_step=self.start, n_steps=self.n_steps)
        first = self._cosim.start()
        self._x[:] = first.zone_temperature
        self._t = 0
        self._records = RECORD.zeros(self.n_steps)
        self._clipped_total = 0
        self._action_shape = self.action_space.shape
        obs = self._observe(self.warmup_steps)
        return obs, {
            "timestamp": self._timestamps[self.warmup_steps],
            "step": 0,
            "zone_temperature": self._x.copy(),
        }

    def _observe(self, row: int) -> np.ndarray:
        obs = self._observer.observe(self._x, row)
        if self.forecast_noise and self.forecast_steps:
            obs[self._forecast_slice] = self._noisy_forecast(obs[self._forecast_slice])
        return obs

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._cosim is None:
            raise RuntimeError("call reset() before step()")
        if self._t >= self.n_steps:
            raise RuntimeError("the episode is over (truncated); call reset()")
        a = action if type(action) is np.ndarray else as_array(action)
        if a.shape != self._action_shape:
            raise ValueError(self._bad_action(a))
        if a.dtype not in KERNEL_DTYPES or not a.flags.carray:
            a = kernel_setpoints(a, self._action_shape)
        clipped = kernel.checked_action(a, self._act)
        if clipped < 0:
            raise non_finite_error(a)
        conflicts = kernel.resolve_setpoints(self._act, self._hsp, self._csp)
        out = self._cosim.step(self._hsp, self._csp)
        t, row = self._t, self.warmup_steps + self._t
        rec = self._records[t]
        self._record(rec, out, conflicts)
        kernel.comfort_and_reward(self._x, row, self._arrays.table, rec)
        self._t = t + 1
        self._clipped_total += clipped
        obs = self._observe(row + 1)
        info = self._info(rec, t, clipped)
        return obs, float(rec[_REWARD]), False, self._t >= self.n_steps, info

    def _record(self, rec: np.ndarray, out: StepOutput, conflicts: int) -> None:
        """The step's record row from EnergyPlus's output (the reward's terms come after)."""
        kwh = self._kwh
        kwh[0], kwh[1] = out.hvac_energy_kwh, out.heating_energy_kwh
        kwh[2], kwh[3] = out.cooling_energy_kwh, out.fan_energy_kwh
        _metered_record(
            rec,
            self._x,
            self._hsp,
            self._csp,
            conflicts,
            out.zone_temperature,
            kwh,
            out.reheat_energy_kwh,
            out.zone_hvac_heat_w,
            self._area,
        )

    def building_model(self) -> Any:
        raise NotImplementedError(
            "the EnergyPlus env has no model of itself to copy (building_model is the RC "
            "env's, for the oracle MPC); run the oracle on CLUE-5Zone-<City>-v0"
        )

    def close(self) -> None:
        self._close_run()
        super().close()

    def _close_run(self) -> None:
        if self._cosim is not None:
            self._cosim.close()
            self._cosim = None

    def __del__(self) -> None:
        # a forgotten env must not leave EnergyPlus's thread or folder behind
        cosim = getattr(self, "_cosim", None)
        if cosim is not None:
            cosim.close()
