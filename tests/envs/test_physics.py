"""Physics tests with known answers for the RC building."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from envs.five_zone_env import FiveZoneEnv
from envs.rules import STEPS_PER_DAY
from envs.schema import CONSTANTS, EPISODE, RECORD
from envs.simulator import DT, BuildingSimulator, EpisodeArrays, building_and_plant
from envs.solar import solar_gains
from envs.thermal import N_INPUTS, build_network, step_integrals
from envs.weather import load_city, to_steps


def _constant_action(heat: float, cool: float) -> np.ndarray:
    return np.array([heat] * 5 + [cool] * 5, dtype=np.float32)


def _run(env: FiveZoneEnv, action: np.ndarray) -> tuple[np.ndarray, list[dict]]:
    env.reset(seed=0)
    temps, infos = [], []
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(action)
        temps.append(info["zone_temperature"].copy())
        infos.append(info)
        done = term or trunc
    return np.array(temps), infos


def test_energy_balance_closes_every_step():
    """Heat in over each step (boundary flows integrated exactly + sources) = heat stored."""
    env = FiveZoneEnv("Pittsburgh", period=("01-09", 2))
    env.reset(seed=0)
    b, plant = env.building, env.plant  # sized for Pittsburgh's site (envs.sizing)
    a_c, b_c = build_network(b).continuous()
    sx, su = step_integrals(a_c, b_c, DT)
    net = build_network(b)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(192):
        sim = env.unwrapped._sim if hasattr(env, "unwrapped") else env._sim
        x0, k = sim.x.copy(), sim.k
        action = rng.uniform(15, 30, 10).astype(np.float32)
        _, _, _, _, info = env.step(action)
        rec = env._records[env._t - 1]
        u = env._arrays.u[k].copy()
        u[20] = RECORD.get(rec, "supply")  # the Warmest manager's supply temperature this step
        rad = plant.people_rad
        q_people = RECORD.get(rec, "q_people")
        u[9:14] += (1 - rad) * q_people + RECORD.get(rec, "q_infil")
        u[9:14] += RECORD.get(rec, "q_hvac")
        u[9:14] += RECORD.get(rec, "q_min_air")  # terminals' outdoor-air minimum
        u[14:19] += rad * q_people
        u[19] += RECORD.get(rec, "q_return")  # the return air's heat into the plenum node
        x1 = sim.x
        stored = float(net.capacity @ (x1 - x0))
        integral = sx @ x0 + su @ u
        boundary = 0.0
        temps_in = {0: u[0], 2: u[6], 3: u[7], 4: u[8], 5: u[20]}
        for i in range(len(x0)):
            for col, g in enumerate(net.boundary[i]):
                if g == 0.0:
                    continue
                t_b = u[1 + i] if col == 1 else temps_in[col]
                boundary += g * (t_b * DT - integral[i])
        sources = DT * float(u[9:20].sum())
        worst = max(worst, abs(stored - boundary - sources) / max(abs(stored), 1e5))
    assert worst < 1e-8


def _hvac_off(consts: np.ndarray) -> np.ndarray:
    """A copy of the plant constants with zero heating and cooling capacity."""
    out = consts.copy()
    CONSTANTS.get(out, "cap_h")[:] = 0.0
    CONSTANTS.get(out, "cap_c")[:] = 0.0
    return out


def _constant_input_simulator(boundary: float, x0: float, n: int) -> BuildingSimulator:
    """All temperature inputs at ``boundary``, no heat sources, HVAC off."""
    b, plant = building_and_plant()
    u = np.zeros((n, N_INPUTS))
    u[:, :9] = boundary
    u[:, 20] = boundary  # supply air
    none = np.zeros((n, 5))
    table = EPISODE.pack_rows(
        {
            "w": u @ plant.bd.T,
            "t_out": boundary,
            "g_inf": none,  # no infiltration
            "occ": none,  # nobody in
            "t_cond": 24.0,
            "oa": 0.0,
            "comfort": np.tile((20.0, 23.5), (n, 1)),
            "energy_weight": 1.0,
            "lambda_e": 1e-4,
            "lambda_t": 1.0,
            "w_out": 0.0,
            "pressure": 101325.0,
            "l_return": 0.0,
            "oa_zone": none,
            "fan_volume": 1.0,
        },
        n,
    )
    consts = _hvac_off(plant.consts)
    return BuildingSimulator(
        dataclasses.replace(plant, consts=consts), EpisodeArrays(table=table, u=u), np.full(12, x0)
    )


def test_steady_state_equals_the_boundary_temperature():
    """With every boundary at 10 °C and no heat sources, every node settles at 10 °C."""
    n = STEPS_PER_DAY * 60
    sim = _constant_input_simulator(boundary=10.0, x0=25.0, n=n)
    for _ in range(n - 2):
        sim.step(_constant_action(15, 30).astype(float))
    np.testing.assert_allclose(sim.x, 10.0, atol=1e-3)


def test_free_floating_building_stays_between_outdoor_and_gain_temperatures():
    env = FiveZoneEnv("Pittsburgh", period=("01-07", 7))
    plant = env.plant
    env.reset(seed=0)
    consts = _hvac_off(plant.consts)
    sim = env._sim
    sim.plant = dataclasses.replace(plant, consts=consts)
    t_out = env._arrays.t_out
    temps, outs = [], []
    for _ in range(env.n_steps):
        k = sim.k
        sim.step(_constant_action(15, 30).astype(float))
        temps.append(sim.x[:5].copy())
        outs.append(t_out[k])
    temps, outs = np.array(temps), np.array(outs)
    # Between outdoor and internal-gain temperatures: never below the coldest outdoor hour.
    assert temps.min() > outs.min()
    assert temps.max() < 40.0


def test_without_gains_a_warm_building_decays_monotonically_to_outdoor():
    """Night-time known answer: outdoor and ground at 0 °C, no sun or gains, HVAC off: every
    zone air node cools monotonically from 20 °C towards 0 °C and never undershoots it."""
    sim = _constant_input_simulator(boundary=0.0, x0=20.0, n=STEPS_PER_DAY * 30)
    prev = sim.x[:5].copy()
    for _ in range(STEPS_PER_DAY * 30 - 2):
        sim.step(_constant_action(15, 30).astype(float))
        assert (sim.x[:5] <= prev + 1e-12).all() and (sim.x[:5] >= 0.0).all()
        prev = sim.x[:5].copy()
    assert sim.x[:5].max() < 1.0


def test_heating_setpoint_21_holds_every_zone_in_pittsburgh_january():
    env = FiveZoneEnv("Pittsburgh", period="jan")
    temps, infos = _run(env, _constant_action(21.0, 30.0))
    q = np.array([i["zone_hvac_heat_w"] for i in infos])
    cap = env.plant.cap_heating
    holding = q < cap - 1e-6  # capacity allows
    assert holding.mean() > 0.99
    assert (temps[holding] >= 21.0 - 0.1).all()
    heated = (q > 1.0) & holding  # heating on, below capacity: at the setpoint
    assert np.abs(temps[heated] - 21.0).max() < 0.1


def test_south_zone_gains_more_winter_noon_sun_than_north_zone():
    b, _ = building_and_plant()
    w = to_steps(load_city("Pittsburgh"))
    loc = w.location
    jan = slice(0, 31 * STEPS_PER_DAY)
    sol = solar_gains(
        b,
        w.midpoints[jan],
        loc.latitude,
        loc.longitude,
        loc.tz_hours,
        loc.elevation,
        w.dni[jan],
        w.dhi[jan],
        w.ghi[jan],
    )
    hour = w.times[jan].hour
    noon = (hour >= 11) & (hour < 13)
    south, north = sol.window_gain[noon, 0].sum(), sol.window_gain[noon, 2].sum()
    assert south > 2.0 * north


@pytest.mark.slow
@pytest.mark.parametrize("city", ["Pittsburgh", "Tucson"])
def test_ten_years_without_drift_or_non_finite_values(city):
    env = FiveZoneEnv(city, period=("01-01", 3650), forecast_steps=0, warmup_days=7)
    env.reset(seed=0)
    action = _constant_action(20.0, 25.0)
    jan_means = []
    for year in range(10):
        temps = np.empty((STEPS_PER_DAY * 365, 5))
        for t in range(STEPS_PER_DAY * 365):
            obs, r, _, _, info = env.step(action)
            temps[t] = info["zone_temperature"]
            if not (np.isfinite(obs).all() and np.isfinite(r)):
                raise AssertionError(f"non-finite value in year {year}, step {t}")
        jan_means.append(temps[: 31 * STEPS_PER_DAY].mean())
    assert np.ptp(jan_means[1:]) < 0.01
    assert abs(jan_means[0] - jan_means[-1]) < 0.1
