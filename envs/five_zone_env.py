"""The five-zone office building as a Gymnasium environment."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from envs import arguments
from envs.building import Building, load_building
from envs.fingerprint import world_fingerprint
from envs.layout import (
    DEFAULT_FORECAST_STEPS,
    FORECAST_VARIABLES,
    N_ZONES,
    SETPOINT_HIGH,
    SETPOINT_LOW,
    observation_layout,
)
from envs.reward import REWARD_WEIGHTS
from envs.rules import (
    HEMISPHERES,
    STEP_HOURS,
    STEPS_PER_DAY,
    STEPS_PER_HOUR,
    YEAR_STEPS,
    hemisphere_of,
)
from envs.schema import RECORD
from envs.simulator import (
    CALENDAR_FIELDS,
    BuildingSimulator,
    EpisodeArrays,
    Plant,
    YearInputs,
    episode_arrays,
    initial_state,
    make_plant,
    year_inputs,
)
from envs.sizing import sized_for_site
from envs.step_io import STEP_INFO_BUILDER, ObservationBuilder, as_array
from envs.weather import TARGET_CITIES, load_city, ornstein_uhlenbeck, read_epw, to_steps

_REC_REWARD, _REC_CONFLICTS = RECORD.offset("reward"), RECORD.offset("conflicts")
# Sinergym's 5Zone weather_variability: (sigma, mu, tau hours); RH sigma drawn in [2, 5].
DRY_BULB_NOISE: tuple[float, float, float] = (1.0, 0.0, 24.0)  # sigma °C, mu, tau h
RH_NOISE: tuple[tuple[float, float], float, float] = ((2.0, 5.0), 0.0, 24.0)  # sigma in [2, 5] %
# Forecast error standard deviation per sqrt(hour of lead time), for forecast_noise=True.
FORECAST_NOISE_STD = (0.5, 3.0, 0.5, 30.0)


def parse_period(period: str | tuple | list) -> tuple[int, int, str]:
    """``(start step of the year, number of steps, label)`` for a ``period`` argument.

    Accepts ``"year"``, a month (``"jan"`` … ``"dec"``), or ``(start, days)`` where start is
    ``"MM-DD"`` or a 1-based day of the year and days an integer in 1..3650.

    Raises:
        envs.arguments.ArgumentTypeError: a value of the wrong type (a ``TypeError``, also a
            ``ValueError``).
        ValueError: an unknown name, an invalid date or day, days out of range.
    """
    return arguments.check_period(period)


@lru_cache(maxsize=8)
def _year(
    building_path: str | None, weather_key: str, holidays: tuple[str, ...], hemisphere: str
) -> tuple[Building, Plant, YearInputs]:
    base = load_building(building_path)
    hourly = read_epw(weather_key) if weather_key.endswith(".epw") else load_city(weather_key)
    # EnergyPlus sizes the HVAC at the weather's site (envs.sizing).
    building = sized_for_site(
        base,
        hourly.location.key,
        hourly.location.elevation,
        hourly.location.latitude,
        weather=weather_key if weather_key.endswith(".epw") else None,
    )
    return (
        building,
        make_plant(building),
        year_inputs(building, to_steps(hourly, STEPS_PER_HOUR), holidays, hemisphere=hemisphere),
    )


class FiveZoneEnv(gym.Env):
    """The DOE five-zone office (5ZoneAutoDXVAV, 463.6 m²) as an RC network on TMY weather.

    ## Description
    Four perimeter zones (SPACE1-1 south-west facing 210°, SPACE2-1 120°, SPACE3-1 30°,
    SPACE4-1 300°; the building is rotated 30°) around a core zone SPACE5-1, with a return
    plenum above. Each zone has an air node and a thermal-mass node; the plenum and the roof
    have one node each (``envs.thermal``). Weather is a real TMY3/IWEC year at 15-minute steps,
    solar gains come from pvlib, internal gains and infiltration follow the epJSON's schedules,
    and the building's VAV-reheat system (EnergyPlus-autosized) serves the zones: supply air
    at the terminals' minimum flow all year, at the warmest temperature in 12–18 °C that lets
    every cooling zone meet its load (EnergyPlus's SetpointManager:Warmest), plus per zone an
    ideal dual-setpoint thermostat that adds reheat (electric, 0.98) or cold air within the
    terminal's limits (``envs.thermal.design_capacities``); the air handler mixes return and
    outdoor air (economizer), a DX coil (low-speed COP 4.2, evaporative-condenser curve) and an
    electric coil bring it to the supply temperature less the fan's heat; the fan follows its
    part-load curve (``envs.kernel``). Calibrated against EnergyPlus 25.2 (``FIDELITY.md``).

    ## Action Space
    ``Box(15, 30, (10,), float32)``: heating setpoints of zones 1–5 then cooling setpoints of
    zones 1–5, °C. With ``shared_setpoints=True``: ``Box(15, 30, (2,))`` = (heating, cooling)
    for every zone (Sinergym's 5Zone action). Values outside [15, 30] are clipped and counted in
    ``info["clipped_actions"]``; a heating setpoint above the cooling one sets both to their
    midpoint (``info["setpoint_conflicts"]``). Any real dtype is accepted (float16/32/64, int,
    uint); NaN, ±inf, a wrong shape or another dtype (bool, complex, object, str) raise
    ``ValueError`` and leave the state unchanged.

    ## Observation Space
    ``Box(float32, (19 + 9·F,))`` with F = ``forecast_steps``; see ``envs.layout`` (or
    ``env.layout.table()``): calendar (month, day, hour, weekday, holiday), outdoor dry bulb,
    humidity, wind, global horizontal radiation, occupants per zone, the five zone air
    temperatures, then the forecast of the 9 disturbances for steps t+1..t+F.

    ## Rewards
    Sinergym's LinearReward form (CLUE paper Eq. 2) over the five zones:
    ``r = -w·λ_E·P - (1-w)·λ_T·mean_z(violation_z)`` with P the HVAC electric power (W),
    violation the distance (°C) of the zone air temperature at the step's end outside the
    comfort band (winter [20, 23.5], summer [23, 26]: Jun 1–Sep 30 north of the equator,
    Dec 1–Mar 31 south of it, ``hemisphere``), λ_E = 1e-4 /W, λ_T = 1 /°C.
    ``reward="clue"``: w = 0.1 while the building is occupied, 1.0 otherwise (the paper);
    ``reward="sinergym"``: w = 0.5. The terms are in ``info`` (``energy_term``,
    ``comfort_term``, ``power_w``, ``energy_kwh``, ``comfort_violation``, ``occupied``, ...).

    ## Starting State
    ``warmup_days`` (default 7) days before the period are simulated under the building's own
    thermostat schedule from 20 °C, as EnergyPlus warms up. ``reset(seed=...)`` is
    deterministic; noise (``weather_noise``, ``forecast_noise``) is drawn from ``np_random``.

    ## Episode End
    Truncated at the end of ``period``; never terminated.

    ## Arguments
    ``city`` (Pittsburgh, Tucson, NewYork or a reference city key) or ``weather`` (any EPW
    path); ``period`` ("year", the default, "jan".."dec", or ``(start "MM-DD" | day of year,
    days)``; ``clue-gym evaluate`` defaults to "jan");
    ``forecast_steps`` (20); ``forecast_noise`` (False); ``weather_noise`` (False);
    ``shared_setpoints`` (False); ``reward`` ("clue" | "sinergym"); ``warmup_days`` (7);
    ``holidays`` (extra "MM-DD" holidays; the building defines none); ``building`` (a data
    file path; default the shipped five-zone building); ``render_mode`` (None | "rgb_array");
    ``hemisphere`` ("auto", the default: the weather site's, from its latitude; "north" |
    "south") for the comfort band's summer.

    ## Version History
    * v0 (pre-release; the id the project documents, so it is kept until the first release):
      VAV-reheat plant; since issue #4 also the supply-air reset (SetpointManager:Warmest,
      12–18 °C), fan heat after the coils, DX low-speed COP on the condenser wet bulb, latent
      coil load, the slab-to-ground link resized, and the ``[calibration]`` fitted to
      EnergyPlus 25.2 (``envs/buildings/FIDELITY.md``). The first release starts the version
      count; any later change to dynamics, observation or reward bumps it.
    * v0, monthly-energy fidelity (same observation, action and reward): an indoor humidity
      state (moisture balance of outdoor air, infiltration, occupants and the coil), the
      two-speed DX coil from the epJSON's curves (capacity and EIR at the entering wet bulb
      and condenser temperature, ADP/bypass-factor SHR, low-speed cycling with its PLF curve,
      speed blending), the zones' cooling capacity scaling with their cooling setpoint, and
      the ``[calibration]`` refitted.
    * v0, return air and roof (same observation, action and reward): the return air is the
      plenum air, a quasi-steady balance of the terminals' actual flows, the lights' return-air
      heat and convection to the plenum's surfaces (no longer the lumped plenum node at the
      minimum flows); the sol-air temperatures use the epJSON's SimpleCombined outside
      coefficient at the local wind, without a sky correction; the ``[calibration]`` refitted.
    * v0, terminal outdoor air and fan density (same observation, action and reward): each VAV
      terminal's flow stays at least at its zone's outdoor-air requirement over the loop's
      outdoor-air fraction, as EnergyPlus holds it (more air at night and on weekends); the
      fan's flow fraction uses the site's standard air density; the ``[calibration]`` refitted.
    * v0, sizing at the site (same observation, action and reward): the terminals, coils and
      fan take EnergyPlus's autosized values at the weather's site (``envs.sizing``: one
      row per shipped city, no longer Pittsburgh's everywhere), and the terminals' and
      outdoor air's volumes become mass at the site's standard density, as EnergyPlus's do;
      the ``[calibration]`` refitted.
    * v0, World v1 (the same dynamics, observations and rewards, bit for bit; issue #14): the
      world fingerprint (``self.world``, ``envs.fingerprint``) names the world every result
      comes from; the observation bounds widened to hold any accepted weather (outdoor
      −70..70 °C, humidity 0..110 %, wind 0..40 m/s, radiation 0..1750 W/m², zones
      −70..80 °C); impossible weather and malformed arguments are refused; the world's
      matrices are computed with one BLAS thread, so the bits no longer depend on the thread
      count (they equal the former one-thread results).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        city: str = "Pittsburgh",
        *,
        weather: str | Path | None = None,
        period: str | tuple = "year",
        forecast_steps: int = DEFAULT_FORECAST_STEPS,
        forecast_noise: bool = False,
        weather_noise: bool = False,
        shared_setpoints: bool = False,
        reward: str = "clue",
        warmup_days: int = 7,
        holidays: tuple[str, ...] = (),
        building: str | Path | None = None,
        render_mode: str | None = None,
        hemisphere: str = "auto",
    ) -> None:
        reward = arguments.check_choice("reward", reward, tuple(REWARD_WEIGHTS))
        render_mode = arguments.check_choice(
            "render_mode", render_mode, (None, *self.metadata["render_modes"])
        )
        warmup_days = arguments.check_warmup_days(warmup_days)
        forecast_steps = arguments.check_forecast_steps(forecast_steps)
        shared_setpoints = arguments.check_bool("shared_setpoints", shared_setpoints)
        forecast_noise = arguments.check_bool("forecast_noise", forecast_noise)
        weather_noise = arguments.check_bool("weather_noise", weather_noise)
        holidays = arguments.check_holidays(holidays)
        hemisphere = arguments.check_choice("hemisphere", hemisphere, ("auto", *HEMISPHERES))
        city = arguments.check_city(city)
        weather_file = arguments.check_weather(weather)
        key = city if weather_file is None else weather_file
        building = arguments.check_building(building)
        self.layout = observation_layout(forecast_steps)
        self.forecast_steps = self.layout.forecast_steps
        self._forecast_slice = self.layout.groups["forecast"]
        self.start, self.n_steps, self.period_label = parse_period(period)
        #: the building data file given (None: the shipped building)
        self.building_file = building
        self.building, self.plant, self._year = _year(self.building_file, key, holidays, hemisphere)
        loc = self._year.weather.location
        self.city = loc.key
        self.location = loc
        #: the comfort band's seasons, "north" or "south" (``hemisphere="auto"``: the site's);
        #: agents built for this env (``for_env``) plan with the same band
        self.hemisphere = hemisphere_of(loc.latitude) if hemisphere == "auto" else hemisphere
        self.target_city = self.city in TARGET_CITIES
        self.shared_setpoints = bool(shared_setpoints)
        self.reward_mode = reward
        self.weather_noise = bool(weather_noise)
        self.forecast_noise = bool(forecast_noise)
        self.warmup_steps = int(warmup_days) * STEPS_PER_DAY
        self.render_mode = render_mode
        self.step_hours = STEP_HOURS
        self.floor_area_m2 = self.building.floor_area
        self.zone_names = self.building.zone_names
        n_act = 2 if self.shared_setpoints else 2 * N_ZONES
        self.action_space = spaces.Box(SETPOINT_LOW, SETPOINT_HIGH, (n_act,), np.float32)
        self.observation_space = spaces.Box(self.layout.low, self.layout.high, dtype=np.float32)
        first = self._year.weather.times[self.start]
        self.period_start = first
        # Year indices of warm-up + episode + forecast margin (the TMY year wraps around).
        span = self.warmup_steps + self.n_steps + self.forecast_steps + 1
        self._index = (self.start - self.warmup_steps + np.arange(span)) % YEAR_STEPS
        self._clean_arrays: EpisodeArrays | None = None
        self._sim: BuildingSimulator | None = None
        #: the world this env simulates (``envs.world_fingerprint``): recorded with every result
        self.world = world_fingerprint(self.city, weather=weather, building=building)

    # -- episode construction -----------------------------------------------------------
    def _disturbances(self) -> tuple[np.ndarray, np.ndarray]:
        """Dry bulb and RH over the episode index, with Sinergym-style OU noise if enabled.

        Noisy values are clipped to the observation bounds of the outdoor temperature and to
        the physical 0..100 % of relative humidity (within its bounds), so that noise never
        leaves ``observation_space`` nor the range the model is defined on."""
        w = self._year.weather
        dry, rh = w.dry_bulb[self._index], w.rel_humidity[self._index]
        if self.weather_noise:
            rng = self.np_random
            s_t, mu_t, tau_t = DRY_BULB_NOISE
            (lo, hi), mu_h, tau_h = RH_NOISE
            n = len(self._index)
            i = self.layout.index("outdoor_temperature")
            dry = np.clip(
                dry + ornstein_uhlenbeck(rng, n, s_t, mu_t, tau_t, self.step_hours),
                float(self.layout.low[i]),
                float(self.layout.high[i]),
            )
            rh = np.clip(
                rh + ornstein_uhlenbeck(rng, n, rng.uniform(lo, hi), mu_h, tau_h, self.step_hours),
                0.0,
                100.0,
            )
        return dry, rh

    def _build_episode(self) -> None:
        dry, rh = self._disturbances()
        if self.weather_noise or self._clean_arrays is None:
            arrays = episode_arrays(
                self.building,
                self.plant,
                self._year,
                self._index,
                dry,
                REWARD_WEIGHTS[self.reward_mode],
            )
            if not self.weather_noise:
                self._clean_arrays = arrays
        else:
            arrays = self._clean_arrays
        y, idx, w = self._year, self._index, self._year.weather
        self._arrays = arrays
        occ = y.occupants[idx]
        sources = dict(zip(CALENDAR_FIELDS, y.calendar[idx].T, strict=True))
        sources.update(
            outdoor_temperature=dry,
            outdoor_humidity=rh,
            wind_speed=w.wind_speed[idx],
            solar_radiation=w.ghi[idx],
        )
        sources.update({f"occupancy_{z + 1}": occ[:, z] for z in range(N_ZONES)})
        self._observer = ObservationBuilder(self.layout, sources)
        self._timestamps = w.times[idx].to_numpy()
        self._occupied = y.occupants[idx] > 0

    # -- Gymnasium API --------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._build_episode()
        sim = BuildingSimulator(self.plant, self._arrays, initial_state(), observer=self._observer)
        sim.warm_up(self._year.calendar[self._index], self.warmup_steps)
        self._sim = sim
        self._t = 0
        self._records = RECORD.zeros(self.n_steps)
        self._clipped_total = 0
        self._action_shape = self.action_space.shape  # a property: read once per episode
        obs = self._observer.observe(sim.x, sim.k)
        if self.forecast_noise and self.forecast_steps:
            obs[self._forecast_slice] = self._noisy_forecast(obs[self._forecast_slice])
        return obs, {
            "timestamp": self._timestamps[self.warmup_steps],
            "step": 0,
            "zone_temperature": sim.x[:N_ZONES].copy(),
        }

    def _noisy_forecast(self, fc: np.ndarray) -> np.ndarray:
        """The forecast ``(9 * F,)`` with Gaussian errors growing with the lead time, clipped to
        the bounds of each variable (relative humidity to the physical 0..100 %)."""
        f = self.forecast_steps
        lead = np.sqrt(np.arange(1, f + 1) * self.step_hours)
        out = fc.reshape(len(FORECAST_VARIABLES), f).copy()
        std = np.array(FORECAST_NOISE_STD)[:, None] * lead
        out[:4] += (self.np_random.standard_normal((4, f)) * std).astype(np.float32)
        block = self.layout.groups["forecast"]
        low = self.layout.low[block].reshape(len(FORECAST_VARIABLES), f)[:4]
        high = self.layout.high[block].reshape(len(FORECAST_VARIABLES), f)[:4].copy()
        high[1] = np.minimum(high[1], 100.0)  # relative humidity: 100 %, within its bounds
        np.clip(out[:4], low, high, out=out[:4])
        return out.ravel()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._sim is None:
            raise RuntimeError("call reset() before step()")
        if self._t >= self.n_steps:
            raise RuntimeError("the episode is over (truncated); call reset()")
        obs, rec, clipped = self._advance(action)
        info = self._info(rec, self._t - 1, clipped)
        return obs.copy(), rec[_REC_REWARD], False, self._t >= self.n_steps, info

    def _advance(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        """One step through the simulator's validated :meth:`BuildingSimulator.step` (this env
        checks only that the shape is its action space's): (observation, record, clipped).

        The observation is the simulator's buffer, rewritten by the next step: copy it."""
        a = action if type(action) is np.ndarray else as_array(action)
        if a.shape != self._action_shape:
            raise ValueError(self._bad_action(a))
        sim, t = self._sim, self._t
        assert sim is not None  # step() checks that reset() came first
        rec = self._records[t]
        sim.step(a, rec, observe=True)
        obs = sim.observation
        self._t = t + 1
        clipped = sim.clipped
        self._clipped_total += clipped
        if self.forecast_noise and self.forecast_steps:
            obs[self._forecast_slice] = self._noisy_forecast(obs[self._forecast_slice])
        return obs, rec, clipped

    def _bad_action(self, a: np.ndarray) -> str:
        want = self.action_space.shape
        hint = ""
        if a.shape == (2,) and want == (10,):
            hint = (
                "; for one (heating, cooling) pair for all zones make the env with "
                "shared_setpoints=True"
            )
        elif a.shape == (10,) and want == (2,):
            hint = "; this env has shared_setpoints=True (2 values); drop it for per-zone actions"
        return f"action has shape {a.shape}, expected {want}{hint}"

    def _info(self, rec: np.ndarray, t: int, clipped: int) -> dict:
        # Values are views of this step's record row (never overwritten within an episode)
        # and numpy scalars: building the dict is on the hot path of every step.
        i = self.warmup_steps + t
        return STEP_INFO_BUILDER.row(
            rec,
            self._arrays.table[i],
            self._timestamps[i],
            t,
            self._occupied[i],
            clipped,
            self._clipped_total,
            int(rec[_REC_CONFLICTS]),
        )

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        from envs.render import render_trajectory

        return render_trajectory(self)

    def occupied_share(self) -> float:
        """The share of the episode's zone-steps with occupants: the building's schedule,
        the same for every agent (the factor from the occupied violation rate to the paper's
        metric, :func:`clue_gym.metrics.paper_violation_rate`)."""
        episode = self._index[self.warmup_steps : self.warmup_steps + self.n_steps]
        return float((self._year.occupants[episode] > 0).mean())

    # -- the model of this building (for the oracle MPC only) ----------------------------
    def building_model(self) -> BuildingSimulator:
        """A copy of the simulator at the current state: ``copy()`` and ``step(action10)``
        without side effects on the env. Only the oracle MPC may use it (see envs docs)."""
        if self._sim is None:
            raise RuntimeError("call reset() before building_model()")
        return self._sim.copy()

    @property
    def current_index(self) -> int:
        """Index of the current step into the episode arrays (warm-up included)."""
        return self.warmup_steps + self._t
