"""Known answers for the two-speed DX coil and the indoor moisture balance."""

from __future__ import annotations

import numpy as np
import pytest

from envs.building import load_building
from envs.dx_coil import (
    D_A0_HS,
    D_A0_LS,
    D_CAP_LS,
    D_COP_LS,
    D_RHO,
    dx_coil,
    enthalpy,
    rated_bypass_constant,
    sensible_heat_ratio,
    t_saturation,
    w_saturation,
)
from envs.five_zone_env import FiveZoneEnv
from envs.schema import RECORD
from envs.simulator import dx_constants

P_STD = 101325.0
T_RATED, WB_RATED = 26.6667, 19.4444


def _rated_inlet() -> float:
    w_s = w_saturation(WB_RATED, P_STD)
    return ((2501.0 - 2.326 * WB_RATED) * w_s - 1.006 * (T_RATED - WB_RATED)) / (
        2501.0 + 1.86 * T_RATED - 4.186 * WB_RATED
    )


def test_saturation_temperature_inverts_the_saturated_enthalpy():
    for t in (-5.0, 10.0, 19.4, 30.0):
        h = enthalpy(t, w_saturation(t, P_STD))
        assert t_saturation(h, P_STD, 45.0) == pytest.approx(t, abs=1e-4)
        assert t_saturation(h, P_STD, t + 0.5) == pytest.approx(t, abs=1e-4)


def test_rated_bypass_factor_reproduces_the_rated_sensible_heat_ratio():
    """At the rating point the ADP/bypass model gives back the SHR the constant came from."""
    sz = load_building().sizing
    w_in = _rated_inlet()
    rho = P_STD / (287.042 * (T_RATED + 273.15) * (1.0 + 1.607858 * w_in))
    for cap, shr, flow in (
        (sz["dx_capacity_w"], sz["dx_rated_shr"], sz["dx_rated_flow_m3s"]),
        (
            sz["dx_capacity_low_speed_w"],
            sz["dx_rated_shr_low_speed"],
            sz["dx_rated_flow_low_speed_m3s"],
        ),
    ):
        a0 = rated_bypass_constant(cap, shr, flow)
        assert 0.0 < np.exp(-a0 / (rho * flow)) < 0.5  # a plausible bypass factor
        assert sensible_heat_ratio(T_RATED, w_in, rho * flow, cap, a0, P_STD) == pytest.approx(
            shr, abs=0.01
        )


def test_low_speed_at_the_rating_point_runs_at_its_rated_cop():
    """Rated inlet, 35 °C condenser, the low speed's full sensible output: the curves are 1 and
    the runtime fraction is 1, so the input is the rated capacity over the rated COP."""
    b = load_building()
    dx = dx_constants(b)
    w_in = _rated_inlet()
    v = b.sizing["dx_rated_flow_low_speed_m3s"]
    cap = dx[D_CAP_LS]
    shr = sensible_heat_ratio(T_RATED, w_in, dx[D_RHO] * v, cap, dx[D_A0_LS], P_STD)
    power, total, rtf = dx_coil(T_RATED, w_in, v, shr * cap * (1 - 1e-9), 35.0, P_STD, dx)
    assert rtf == pytest.approx(1.0, abs=1e-6)
    assert total == pytest.approx(cap, rel=0.02)  # the curves are ~1 at the rating point
    assert power == pytest.approx(total / dx[D_COP_LS], rel=0.02)
    assert dx[D_A0_HS] > dx[D_A0_LS] > 0.0


def test_cycling_costs_more_per_unit_cooling_than_full_load():
    dx = dx_constants(load_building())
    w_in = _rated_inlet()
    full = dx_coil(T_RATED, w_in, 1.0, 15000.0, 24.0, P_STD, dx)
    part = dx_coil(T_RATED, w_in, 1.0, 1500.0, 24.0, P_STD, dx)
    assert part[0] / part[1] > full[0] / full[1]  # the PLF curve's cycling loss
    assert part[2] < full[2] <= 1.0


def test_indoor_humidity_stays_physical_over_a_humid_summer_week():
    """The moisture state stays positive and below outdoor-plus-occupants levels (at night the
    cycling coil dries the recirculated air to a few g/kg, as EnergyPlus's does)."""
    env = FiveZoneEnv("NewYork", period=("07-10", 7))
    env.reset(seed=0)
    a = np.array([20.0] * 5 + [24.0] * 5, dtype=np.float32)
    done = False
    while not done:
        *_, term, trunc, _ = env.step(a)
        done = term or trunc
    w = RECORD.get(env._records, "humidity")
    latent = RECORD.get(env._records, "latent")
    assert np.isfinite(w).all() and (w > 0.0).all() and (w < 0.025).all()
    assert latent.max() > 1000.0  # the coil dehumidifies in a humid July
