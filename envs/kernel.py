"""The per-step simulation kernel (numba-compiled): free response, ideal HVAC, power, reward.

One call advances one building one step. Everything exogenous was folded into per-step arrays
beforehand (:mod:`envs.simulator`), so the kernel does only what depends on the state and the
action:

1. State-dependent heat inputs from the start-of-step air temperature ``Ta``: occupants'
   sensible heat (EnergyPlus polynomial ``c0 + c1 Ta + c2 Ta²`` per person, split radiant to
   mass / convective to air) and infiltration ``G_eff (T_out − Ta)``. ``G_eff = G φ(G dt/C)``
   with ``φ(z) = (1 − e^{−z})/z`` is the exact mean exchange of an air node with outdoor air
   over the step, so this explicit term can never overshoot the outdoor temperature, for any
   wind speed: the scheme stays unconditionally stable.
2. Free response ``x_f = Ad x + w[k] + Bq_air q_air + Bq_mass q_mass`` (exact ZOH).
3. Ideal dual-setpoint thermostat: per zone, heat if ``x_f`` is below the heating setpoint,
   cool if above the cooling one; the heat rates ``q`` (held over the step) that put the
   active zones exactly at their setpoint at the step's end solve the small linear system
   ``Gq[A, A] q_A = target_A − x_f[A]`` (zones couple through walls within a step). Rates are
   clipped to capacity; a clipped zone leaves the active set with its rate fixed, and zones
   pushed out of their band by the others' HVAC join it (an active-set loop, ≤ 10 passes).
   The rates are first found at the warmest supply air (18 °C, the network's); if a cooling
   zone then needs colder air at its terminal's maximum flow, the supply temperature drops
   (SetpointManager:Warmest, down to 12 °C), the minimum-flow air's effect on the free
   response is shifted accordingly (``mats`` column 22) and the thermostat is solved again.
   The terminals' flows then give the return air's heat into the plenum (:func:`_return_air`,
   ``mats`` column 23), and the thermostat is solved once more with it.
4. Electric power of the VAV-reheat plant (:func:`_plant_power`), then the indoor humidity
   ratio (a second state, ``hum``: moisture balance of outdoor air, infiltration, occupants
   and the DX coil's dehumidification, :func:`_moisture_step`), then the comfort violations
   and the reward (:func:`comfort_and_reward`), then the next observation (:func:`observe`).

The arrays' layouts (offsets below) are declared once in :mod:`envs.schema`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from envs import rules
from envs.dx_coil import D_MOISTURE_MASS, D_RHO, DX_COLS, dx_coil
from envs.schema import CONSTANTS, EPISODE, RECORD, check_compiled_against

SCHEMA_DIGEST = "be6037dcfa574ce1"  # envs.schema.DIGEST this kernel was written against
check_compiled_against(__name__, SCHEMA_DIGEST)

N_Z = 5
# Offsets into the step record (:data:`envs.schema.RECORD`); numba freezes module-level ints.
REC_POWER, REC_HEAT, REC_COOL = RECORD.offset("power"), RECORD.offset("heat"), RECORD.offset("cool")
REC_FAN, REC_AHU_HEAT = RECORD.offset("fan"), RECORD.offset("ahu_heat")
REC_ZONE_POWER = RECORD.offset("zone_power")  # 5 columns
REC_VIOLATION = RECORD.offset("violation")  # 5 columns
REC_Q_HVAC = RECORD.offset("q_hvac")  # 5 columns (W into each zone's air, + heat / − cool)
REC_REWARD = RECORD.offset("reward")
REC_ENERGY_TERM, REC_COMFORT_TERM = RECORD.offset("energy_term"), RECORD.offset("comfort_term")
REC_Q_PEOPLE = RECORD.offset("q_people")  # 5 columns, sensible occupant heat (W)
REC_Q_INFIL = RECORD.offset("q_infil")  # 5 columns, infiltration heat (W)
REC_HSP, REC_CSP = RECORD.offset("hsp"), RECORD.offset("csp")  # 5 columns each, applied
REC_TEMP = RECORD.offset("temp")  # 5 columns, zone air temperature at the step's end
REC_CONFLICTS = RECORD.offset("conflicts")  # zones whose heating setpoint exceeded cooling
REC_ENERGY = RECORD.offset("energy")  # kWh this step
REC_ZONE_ENERGY = RECORD.offset("zone_energy")  # 5 columns, kWh
REC_FLOW = RECORD.offset("flow")  # supply air flow, m³/s
REC_SUPPLY = RECORD.offset("supply")  # supply air temperature (SetpointManager:Warmest), °C
REC_LATENT = RECORD.offset("latent")  # latent load on the DX coil, W
REC_HUMIDITY = RECORD.offset("humidity")  # indoor humidity ratio at the step's end, kg/kg
REC_DX_RUNTIME = RECORD.offset("dx_runtime")  # DX coil runtime fraction
REC_COIL_SENSIBLE = RECORD.offset("coil_sensible")  # sensible load on the DX coil, W
REC_T_RETURN = RECORD.offset("t_return")  # return air (the plenum air) temperature, °C
REC_Q_RETURN = RECORD.offset("q_return")  # heat the return air gives the plenum node, W
REC_Q_MIN_AIR = RECORD.offset("q_min_air")  # 5 columns: terminals' extra minimum air, W
N_REC = RECORD.width
STEP_KWH_PER_W = rules.STEP_KWH_PER_W
STEP_SECONDS = rules.STEP_SECONDS
DESIGN_COOLING_SETPOINT = 23.9  # °C, the zone temperature the cooling capacities are sized at


@njit(cache=True)
def _solve_active(gq, rhs, active, n_active, q_out):
    """Solve gq[A, A] q_A = rhs_A by Gaussian elimination with partial pivoting."""
    m = np.zeros((n_active, n_active + 1))
    for i in range(n_active):
        for j in range(n_active):
            m[i, j] = gq[active[i], active[j]]
        m[i, n_active] = rhs[active[i]]
    for c in range(n_active):
        p = c
        for r in range(c + 1, n_active):
            if abs(m[r, c]) > abs(m[p, c]):
                p = r
        if p != c:
            for j in range(n_active + 1):
                m[c, j], m[p, j] = m[p, j], m[c, j]
        for r in range(c + 1, n_active):
            f = m[r, c] / m[c, c]
            for j in range(c, n_active + 1):
                m[r, j] -= f * m[c, j]
    for i in range(n_active - 1, -1, -1):
        s = m[i, n_active]
        for j in range(i + 1, n_active):
            s -= m[i, j] * q_out[active[j]]
        q_out[active[i]] = s / m[i, i]


@njit(cache=True)
def ideal_hvac(xf_air, gq, hsp, csp, cap_h, cap_c, q):
    """Heat rates ``q`` (5,) that hold each zone within [hsp, csp] at the step's end.

    Args:
        xf_air: ``(5,)`` free-response air temperatures at the step's end.
        gq: ``(5, 5)`` end-of-step air temperature response to a unit heat rate per zone.
        hsp, csp: ``(5,)`` heating and cooling setpoints.
        cap_h, cap_c: ``(5,)`` heating and cooling capacities (W, positive).
        q: ``(5,)`` output, W (+ heating, − cooling).
    """
    mode = np.zeros(N_Z, dtype=np.int64)  # +1 heat to hsp, -1 cool to csp, 0 float, 2 fixed
    for z in range(N_Z):
        q[z] = 0.0
        if xf_air[z] < hsp[z]:
            mode[z] = 1
        elif xf_air[z] > csp[z]:
            mode[z] = -1
    active = np.zeros(N_Z, dtype=np.int64)
    rhs = np.zeros(N_Z)
    for _ in range(10):
        n_active = 0
        for z in range(N_Z):
            if mode[z] == 1 or mode[z] == -1:
                active[n_active] = z
                n_active += 1
        if n_active == 0:
            break
        for i in range(n_active):
            z = active[i]
            target = hsp[z] if mode[z] == 1 else csp[z]
            s = target - xf_air[z]
            for j in range(N_Z):
                if mode[j] == 2:
                    s -= gq[z, j] * q[j]
            rhs[z] = s
        _solve_active(gq, rhs, active, n_active, q)
        changed = False
        for i in range(n_active):
            z = active[i]
            lo = 0.0 if mode[z] == 1 else -cap_c[z]
            hi = cap_h[z] if mode[z] == 1 else 0.0
            if q[z] < lo or q[z] > hi:
                q[z] = min(max(q[z], lo), hi)
                mode[z] = 2
                changed = True
        # Zones left floating may have been pushed out of band by the neighbours' HVAC.
        for z in range(N_Z):
            if mode[z] == 0:
                t = xf_air[z]
                for j in range(N_Z):
                    t += gq[z, j] * q[j]
                if t < hsp[z] - 1e-9:
                    mode[z] = 1
                    changed = True
                elif t > csp[z] + 1e-9:
                    mode[z] = -1
                    changed = True
        if not changed:
            break


@njit(cache=True)
def resolve_setpoints(action, hsp, csp):
    """Per-zone setpoints from a 10-value action; a heating setpoint above the cooling one is
    resolved by setting both to their midpoint (returns the number of such zones): the rule of
    :func:`envs.rules.resolve_setpoint_conflicts`, compiled per zone (a test keeps them equal)."""
    conflicts = 0
    for z in range(N_Z):
        h, c = action[z], action[N_Z + z]
        if h > c:
            h = c = 0.5 * (h + c)
            conflicts += 1
        hsp[z] = h
        csp[z] = c
    return conflicts


# Offsets into the episode table ``ep`` (n_steps, EP_COLS) (:data:`envs.schema.EPISODE`).
EP_W = EPISODE.offset("w")  # 12 columns: Bd u_exo[k], the exogenous response
EP_T_OUT = EPISODE.offset("t_out")
EP_G_INF = EPISODE.offset("g_inf")  # 5 columns: effective infiltration conductance, W/K
EP_OCC = EPISODE.offset("occ")  # 5 columns: occupants
EP_T_COND = EPISODE.offset("t_cond")  # DX condenser inlet temperature, °C
EP_OA = EPISODE.offset("oa")  # minimum outdoor-air flow (m³/s): design × Min OA Sched
EP_COMFORT = EPISODE.offset("comfort")  # 2 columns: comfort band
EP_ENERGY_WEIGHT = EPISODE.offset("energy_weight")  # the reward's w
EP_LAMBDA_E, EP_LAMBDA_T = EPISODE.offset("lambda_e"), EPISODE.offset("lambda_t")
EP_W_OUT = EPISODE.offset("w_out")  # outdoor humidity ratio, kg/kg
EP_PRESSURE = EPISODE.offset("pressure")  # station pressure, Pa
EP_L_RETURN = EPISODE.offset("l_return")  # the lights' return-air heat (plenum air), W
EP_OA_ZONE = EPISODE.offset("oa_zone")  # 5 columns: the terminals' outdoor air, m³/s
EP_FAN_VOLUME = EPISODE.offset("fan_volume")  # fan volume per model flow
EP_COLS = EPISODE.width
# Offsets into the plant constants ``consts`` (CONST_COLS,) (:data:`envs.schema.CONSTANTS`).
C_PEOPLE = CONSTANTS.offset("people")  # 3: sensible polynomial c0, c1, c2
C_RAD = CONSTANTS.offset("rad")  # 5: occupants' radiant fraction
C_CAP_H, C_CAP_C = CONSTANTS.offset("cap_h"), CONSTANTS.offset("cap_c")  # 5 each, W
C_V_MIN, C_V_MAX = CONSTANTS.offset("v_min"), CONSTANTS.offset("v_max")  # 5 each, m³/s
C_AREA = CONSTANTS.offset("area")  # 5: floor-area fractions
C_TS, C_RHOCP = CONSTANTS.offset("ts"), CONSTANTS.offset("rhocp")  # supply air °C, ρc
C_ECON_LO, C_ECON_HI = CONSTANTS.offset("econ_lo"), CONSTANTS.offset("econ_hi")
C_FAN_W, C_V_DESIGN = CONSTANTS.offset("fan_w"), CONSTANTS.offset("v_design")
C_FAN_C, C_FAN_MIN = CONSTANTS.offset("fan_c"), CONSTANTS.offset("fan_min")  # curve c1..c4
C_REHEAT_EFF, C_MAIN_EFF = CONSTANTS.offset("reheat_eff"), CONSTANTS.offset("main_eff")
C_BASIN_W, C_BASIN_SP = CONSTANTS.offset("basin_w"), CONSTANTS.offset("basin_sp")
C_COOL_SCALE = CONSTANTS.offset("cool_scale")  # calibrated DX load factor
C_TS_MIN, C_FAN_AIR = CONSTANTS.offset("ts_min"), CONSTANTS.offset("fan_air")
C_ACTIVITY, C_RHO_HFG = CONSTANTS.offset("activity"), CONSTANTS.offset("rho_hfg")
C_DX = CONSTANTS.offset("dx")  # DX_COLS: the DX coil and the moisture balance
C_PLENUM_G = CONSTANTS.offset("plenum_g")  # plenum air to its surfaces (convection), W/K
C_PLENUM_CAP = CONSTANTS.offset("plenum_cap")  # the plenum node's heat capacity, J/K
C_AIR_CAP = CONSTANTS.offset("air_cap")  # 5: the zone air nodes' heat capacities, J/K
CONST_COLS = CONSTANTS.width
assert CONSTANTS.size("dx") == DX_COLS
PLENUM_NODE = 10
LOW, HIGH = rules.SETPOINT_LOW, rules.SETPOINT_HIGH
#: ``step_kernel``'s status for an action of another length than 10 or 2 (nothing changed).
BAD_LENGTH = -2
#: ``step_kernel``'s status for a NaN or infinite action value (nothing changed).
NOT_FINITE = -1


@njit(cache=True)
def checked_action(action, act):
    """Expand a 2- or 10-value action into ``act`` (10,), clipped to [LOW, HIGH].

    Returns the number of clipped values, or :data:`BAD_LENGTH` / :data:`NOT_FINITE` for an
    action of another length / with a NaN or infinite value (then nothing else is touched, so
    the caller can raise with the state unchanged). The callers check both before (this is the
    compiled code's own guard against reading past the action)."""
    n = action.shape[0]
    if n != 2 * N_Z and n != 2:
        return BAD_LENGTH
    for i in range(n):
        if not np.isfinite(action[i]):
            return NOT_FINITE
    clipped = 0
    for i in range(2 * N_Z):
        v = float(action[i]) if n == 2 * N_Z else float(action[i // N_Z])
        if v < LOW:
            v = LOW
            clipped += 1
        elif v > HIGH:
            v = HIGH
            clipped += 1
        act[i] = v
    if n == 2:
        clipped = (clipped + N_Z - 1) // N_Z
    return clipped


@njit(cache=True)
def first_non_finite_row(actions):
    """The first row of ``actions`` ``(n, n_act)`` with a NaN or infinite value, or -1."""
    for i in range(actions.shape[0]):
        for j in range(actions.shape[1]):
            if not np.isfinite(actions[i, j]):
                return i
    return -1


@njit(cache=True)
def step_kernel(x, hum, k, action, mats, ep, consts, head, forecast, zone_at, fc_at, obs, rec):
    """Advance one building one step in place, write the step's record and next observation.

    Args:
        x: ``(12,)`` state (°C), updated in place.
        hum: ``(1,)`` indoor humidity ratio (kg/kg), updated in place.
        k: step index into the episode table.
        action: ``(10,)`` [heating 1..5, cooling 1..5] or ``(2,)`` shared setpoints, °C.
        mats: ``(12, 24)`` = [Ad | Bq_air | Bq_mass | Bd_supply | Bq_plenum] (response to
            heat into zone air / mass, to the supply-air temperature and to heat into the
            plenum node).
        ep: ``(n_steps, EP_COLS)`` per-step exogenous table; consts: ``(CONST_COLS,)``.
        head, forecast, zone_at, fc_at: the observation's sources and where its parts go
            (see :func:`observe`).
        obs: ``(obs_dim,)`` float32 output for the observation at step k + 1 (``(0,)``: none).
        rec: ``(N_REC,)`` output row.

    Returns:
        The number of clipped action values, or :data:`BAD_LENGTH` / :data:`NOT_FINITE`
        (nothing changed).
    """
    act = np.empty(2 * N_Z)
    clipped = checked_action(action, act)
    if clipped < 0:
        return clipped
    hsp = np.empty(N_Z)
    csp = np.empty(N_Z)
    rec[REC_CONFLICTS] = resolve_setpoints(act, hsp, csp)
    q_air = np.empty(N_Z)
    q_mass = np.empty(N_Z)
    t_out = ep[k, EP_T_OUT]
    # The terminals' minimum flows, lifted by their outdoor-air requirement (at night) above
    # the constant minimum that the network carries: the extra air, at the network's supply
    # temperature, is an explicit exchange with the zone air (as infiltration).
    v_floor = np.empty(N_Z)
    _terminal_minimum(x, k, ep, consts, v_floor)
    q_x = np.empty(N_Z)
    for z in range(N_Z):
        g = consts[C_RHOCP] * (v_floor[z] - consts[C_V_MIN + z])
        ratio = g * STEP_SECONDS / consts[C_AIR_CAP + z]
        phi = -np.expm1(-ratio) / ratio if ratio > 1e-12 else 1.0
        q_x[z] = g * phi * (consts[C_TS] - x[z])
    for z in range(N_Z):
        rec[REC_HSP + z] = hsp[z]
        rec[REC_CSP + z] = csp[z]
        ta = x[z]
        sens = ep[k, EP_OCC + z] * (
            consts[C_PEOPLE] + consts[C_PEOPLE + 1] * ta + consts[C_PEOPLE + 2] * ta * ta
        )
        inf = ep[k, EP_G_INF + z] * (t_out - ta)
        rec[REC_Q_PEOPLE + z] = sens
        rec[REC_Q_INFIL + z] = inf
        rad = consts[C_RAD + z]
        q_air[z] = (1.0 - rad) * sens + inf + q_x[z]
        q_mass[z] = rad * sens
    n = x.shape[0]
    xf = np.empty(n)
    for i in range(n):
        s = ep[k, EP_W + i]
        for j in range(n):
            s += mats[i, j] * x[j]
        for z in range(N_Z):
            s += mats[i, n + z] * q_air[z] + mats[i, n + N_Z + z] * q_mass[z]
        xf[i] = s
    q = np.zeros(N_Z)
    gq = mats[:N_Z, n : n + N_Z]
    cap_h = consts[C_CAP_H : C_CAP_H + N_Z]
    # The terminal's extra cold air can pull the zone only towards the coldest supply air: the
    # design capacity (zone at the design cooling setpoint) scales with csp − T_s,min.
    cap_c = np.empty(N_Z)
    for z in range(N_Z):
        cap_c[z] = (
            consts[C_CAP_C + z]
            * max(csp[z] - consts[C_TS_MIN], 0.0)
            / (DESIGN_COOLING_SETPOINT - consts[C_TS_MIN])
        )
    ideal_hvac(xf[:N_Z], gq, hsp, csp, cap_h, cap_c, q)
    ts = _warmest_supply(xf, gq, q, q_x, consts)
    if ts < consts[C_TS] - 1e-9:  # colder supply air: the free response and the rates change
        col = n + 2 * N_Z
        for i in range(n):
            xf[i] += mats[i, col] * (ts - consts[C_TS])
        ideal_hvac(xf[:N_Z], gq, hsp, csp, cap_h, cap_c, q)
    # The return air's heat into the plenum follows the terminals' flows: from this solve's,
    # then the thermostat is solved again with it (the zones feel the plenum only through
    # their ceilings, so the flows hardly change).
    t_end = np.empty(N_Z)
    v = np.empty(N_Z)
    for z in range(N_Z):
        t = xf[z]
        for j in range(N_Z):
            t += gq[z, j] * q[j]
        t_end[z] = t
    _zone_flows(t_end, q, ts, v_floor, consts, v)
    q_ret, t_ret = _return_air(t_end, x[PLENUM_NODE], v, ep[k, EP_L_RETURN], consts)
    col = n + 2 * N_Z + 1
    for i in range(n):
        xf[i] += mats[i, col] * q_ret
    ideal_hvac(xf[:N_Z], gq, hsp, csp, cap_h, cap_c, q)
    rec[REC_SUPPLY] = ts
    rec[REC_T_RETURN] = t_ret
    rec[REC_Q_RETURN] = q_ret
    for i in range(n):
        s = xf[i]
        for z in range(N_Z):
            s += mats[i, n + z] * q[z]
        x[i] = s
    for z in range(N_Z):
        rec[REC_TEMP + z] = x[z]
    f_oa, v_tot, latent = _plant_power(x, hum, k, q, q_x, v_floor, ep, consts, rec)
    _moisture_step(hum, k, ep, consts, rec, f_oa, v_tot, latent)
    comfort_and_reward(x, k, ep, rec)
    if obs.shape[0] > 0:
        observe(x, k + 1, head, forecast, zone_at, fc_at, obs)
    return clipped


@njit(cache=True)
def _terminal_minimum(x, k, ep, consts, v_floor):
    """Each terminal's minimum flow ``v_floor`` (5,) m³/s: its constant minimum, or more if its
    outdoor-air requirement (``EP_OA_ZONE``) over the air loop's outdoor-air fraction asks for
    more (EnergyPlus's VAV terminal with a DesignSpecification:OutdoorAir), up to the maximum.

    The air loop's fraction is this step's estimate of :func:`_plant_power`'s: the
    proportional minimum, or the economizer's (return air at the plenum node's start-of-step
    temperature, coil target at the warmest supply air); EnergyPlus too uses the loop's fraction
    of its previous iteration."""
    f = min(ep[k, EP_OA] / consts[C_V_DESIGN], 1.0)
    t_out, t_ret = ep[k, EP_T_OUT], x[PLENUM_NODE]
    if consts[C_ECON_LO] <= t_out <= consts[C_ECON_HI] and t_out < t_ret - 1e-9:
        f = min(max((t_ret - consts[C_TS]) / (t_ret - t_out), f), 1.0)
    for z in range(N_Z):
        v = consts[C_V_MIN + z]
        if f > 1e-9:
            v = max(v, min(ep[k, EP_OA_ZONE + z] / f, consts[C_V_MAX + z]))
        v_floor[z] = v


@njit(cache=True)
def _warmest_supply(xf, gq, q, q_x, consts):
    """SetpointManager:Warmest: the warmest supply air (within [T_min, T_max]) that lets every
    cooling zone meet its load at the terminal's maximum flow.

    ``q`` are the rates at the maximum (the network's) supply temperature ``T_max``; a zone's
    total cooling load at its end-of-step temperature ``T_z`` is then
    ``ρc V_min (T_z − T_max) − q_z``, and it needs supply air at ``T_z − load / (ρc V_max)``.
    """
    rc = consts[C_RHOCP]
    t_max = consts[C_TS]
    ts = t_max
    for z in range(N_Z):
        if q[z] < 0.0:
            tz = xf[z]
            for j in range(N_Z):
                tz += gq[z, j] * q[j]
            load = rc * consts[C_V_MIN + z] * (tz - t_max) - q[z] - q_x[z]
            ts = min(ts, tz - load / (rc * consts[C_V_MAX + z]))
    return max(ts, consts[C_TS_MIN])


@njit(cache=True)
def _zone_flows(t_air, q, ts, v_floor, consts, v):
    """Each terminal's supply flow ``v`` (5,) m³/s for the heat rates ``q`` (5,) W at supply
    air ``ts`` °C: the minimum flow while heating (the coil reheats it), opened by
    ``(−q) / (ρc (T_z − T_s))`` while cooling (``t_air`` (5,): the zones' temperatures)."""
    rc = consts[C_RHOCP]
    for z in range(N_Z):
        v[z] = v_floor[z]
        if q[z] < 0.0:
            v[z] += -q[z] / (rc * max(t_air[z] - ts, 1.0))


@njit(cache=True)
def _return_air(t_zone, t_plenum, v, lights, consts):
    """Heat (W) the return air gives the plenum node, and the return air temperature (°C).

    The zones' air (flows ``v`` (5,) m³/s at ``t_zone`` (5,) °C) and the lights' return-air
    heat ``lights`` (W) enter the plenum air, which exchanges ``G`` (convection, W/K) with the
    plenum's surfaces, the node at ``t_plenum``. The air's own capacity is small (a time
    constant of minutes), so it is in steady state: ``T_ret = (Σ ṁc_z T_z + L + G T_p) /
    (Σ ṁc_z + G)``, and the node gains ``G (T_ret − T_p) = a (T̄_z − T_p) + G/(ṁc + G) L``
    with ``a = ṁc G / (ṁc + G)``. That exchange is explicit in ``T_p`` (start of step), at
    its exact mean over the step ``a φ(a dt / C_p)`` (as for infiltration): stable for any flow.
    """
    rc, g = consts[C_RHOCP], consts[C_PLENUM_G]
    m, mt = 0.0, 0.0
    for z in range(N_Z):
        m += rc * v[z]
        mt += rc * v[z] * t_zone[z]
    a = m * g / (m + g)
    ratio = a * STEP_SECONDS / consts[C_PLENUM_CAP]
    phi = -np.expm1(-ratio) / ratio if ratio > 1e-12 else 1.0
    q_ret = a * phi * (mt / m - t_plenum) + g / (m + g) * lights
    return q_ret, t_plenum + q_ret / g


@njit(cache=True)
def _moisture_step(hum, k, ep, consts, rec, f, v_tot, latent):
    """Advance the indoor humidity ratio ``hum[0]`` (zones and plenum, one well-mixed volume).

    ``M dw/dt = ṁ_s (w_s − w) + ṁ_inf (w_out − w) + L / h_fg``: supply air at the coil's outlet
    humidity ``w_s = f w_out + (1 − f) w₀ − latent / (h_fg ṁ_s)`` (held over the step, from the
    start-of-step ``w₀``), infiltration, and the occupants' latent heat ``L`` (their total heat
    less the sensible part). Integrated exactly over the step for ``w``; as ``w_s`` can fall
    by at most what ``w₀`` does, the update is monotone and stable for any flow.
    """
    occ, sens = 0.0, 0.0
    m_inf = 0.0
    for z in range(N_Z):
        occ += ep[k, EP_OCC + z]
        sens += rec[REC_Q_PEOPLE + z]
        m_inf += ep[k, EP_G_INF + z]
    dx = consts[C_DX : C_DX + DX_COLS]
    h_fg = consts[C_RHO_HFG] / dx[D_RHO]
    people = max(occ * consts[C_ACTIVITY] - sens, 0.0)
    m_inf *= dx[D_RHO] / consts[C_RHOCP]
    m_s = dx[D_RHO] * v_tot
    w0, w_out = hum[0], ep[k, EP_W_OUT]
    w_s = f * w_out + (1.0 - f) * w0 - latent / (h_fg * max(m_s, 1e-9))
    m = m_s + m_inf
    w_eq = (m_s * w_s + m_inf * w_out + people / h_fg) / max(m, 1e-9)
    decay = np.exp(-m * STEP_SECONDS / dx[D_MOISTURE_MASS])
    hum[0] = w_eq + (w0 - w_eq) * decay
    rec[REC_HUMIDITY] = hum[0]


@njit(cache=True)
def observe(x, i, head, forecast, zone_at, fc_at, obs):
    """Write the observation of step ``i`` into ``obs`` ``(obs_dim,)`` float32.

    The parts and their places come from :class:`envs.layout.ObservationLayout` (through
    :class:`envs.simulator.ObservationBuilder`): ``head`` ``(n_steps, n_head)`` float32, the
    exogenous fields at ``obs[:n_head]``; the zone air temperatures ``x[:5]`` at ``zone_at``;
    from ``fc_at`` on the forecast, variable-major, the values of ``forecast``
    ``(n_variables, n_steps)`` at steps ``i + 1 ..`` (as many as fit).
    """
    for j in range(head.shape[1]):
        obs[j] = head[i, j]
    pos = fc_at
    for z in range(N_Z):
        obs[zone_at + z] = x[z]
    f = (obs.shape[0] - pos) // forecast.shape[0]
    for v in range(forecast.shape[0]):
        for j in range(f):
            obs[pos] = forecast[v, i + 1 + j]
            pos += 1


@njit(cache=True)
def zone_power(reheat, area_fraction, shared):
    """A zone's share of the HVAC power (W): its own terminal's reheat plus its floor-area
    fraction of the plant every zone shares (the air handler's coil, the DX coil, the fan)."""
    return reheat + area_fraction * shared


@njit(cache=True)
def _reheat(q, z, consts):
    """Zone ``z``'s terminal reheat power (W) for its heat rate ``q[z]`` (0 while cooling)."""
    return q[z] / consts[C_REHEAT_EFF] if q[z] >= 0.0 else 0.0


@njit(cache=True)
def _plant_power(x, hum, k, q, q_x, v_floor, ep, consts, rec):
    """The VAV-reheat plant's electricity for this step's heat rates; writes the record's
    power, flow and coil fields and returns ``(outdoor-air fraction, total flow m³/s, latent
    load W)`` for :func:`_moisture_step`.

    Terminals: a zone that heats runs at minimum flow and reheats (``q / η``); a zone that cools
    opens to ``V_min + (−q) / (ρc (T_z − T_s))``, at this step's supply temperature ``T_s``
    (:func:`_warmest_supply`). Air handler: the return air (the plenum air, :func:`_return_air`)
    mixes with outdoor air (the proportional minimum fraction, or more when the economizer's
    dry-bulb limits allow and it helps reach the coil target); the fan follows its part-load
    curve on the total flow and its heat warms the air after the coils, so they aim at
    ``T_s − P_fan / (ρc V)`` (SetpointManager:MixedAir); the two-speed DX coil cools the mix
    down to that (:func:`envs.dx_coil.dx_coil`: its capacity, EIR, SHR and cycling at the mix's
    wet bulb, from the start-of-step indoor humidity ``hum`` (read only), and the condenser
    inlet temperature; times the calibrated load factor; plus the basin heater below its
    setpoint while the compressor is off, W/K); the main electric coil heats it up to it.
    """
    rc = consts[C_RHOCP]
    ts = rec[REC_SUPPLY]
    t_out = ep[k, EP_T_OUT]
    reheat = 0.0
    v_tot = 0.0
    v = np.empty(N_Z)
    _zone_flows(x, q, ts, v_floor, consts, v)
    for z in range(N_Z):
        reheat += _reheat(q, z, consts)
        v_tot += v[z]
        rec[REC_Q_HVAC + z] = q[z]
        rec[REC_Q_MIN_AIR + z] = q_x[z]
    # The model's flows are sea-level volumes (ρ = RHO_AIR); the fan moves the site's volume
    # (EnergyPlus: mass over the standard density at the site's elevation).
    ff = min(max(v_tot * ep[k, EP_FAN_VOLUME] / consts[C_V_DESIGN], consts[C_FAN_MIN]), 1.0)
    c1, c2, c3, c4 = consts[C_FAN_C], consts[C_FAN_C + 1], consts[C_FAN_C + 2], consts[C_FAN_C + 3]
    fan_el = consts[C_FAN_W] * (c1 + c2 * ff + c3 * ff * ff + c4 * ff * ff * ff)
    # The draw-through fan heats the air after the coils (SetpointManager:MixedAir): the coils
    # aim at the supply temperature less the fan's temperature rise.
    t_coil = ts - consts[C_FAN_AIR] * fan_el / (rc * v_tot)
    t_ret = rec[REC_T_RETURN]  # the plenum air (:func:`_return_air`)
    # Controller:OutdoorAir "ProportionalMinimum": the minimum outdoor-air fraction is the design
    # minimum over the design supply flow, whatever the current flow.
    f = min(ep[k, EP_OA] / consts[C_V_DESIGN], 1.0)
    if consts[C_ECON_LO] <= t_out <= consts[C_ECON_HI] and t_out < t_ret - 1e-9:
        f = min(max((t_ret - t_coil) / (t_ret - t_out), f), 1.0)
    t_mix = f * t_out + (1.0 - f) * t_ret
    w_mix = f * ep[k, EP_W_OUT] + (1.0 - f) * hum[0]
    sensible = rc * v_tot * max(t_mix - t_coil, 0.0)
    p_dx, total, rtf = dx_coil(
        t_mix,
        w_mix,
        v_tot,
        sensible,
        ep[k, EP_T_COND],
        ep[k, EP_PRESSURE],
        consts[C_DX : C_DX + DX_COLS],
    )
    latent = max(total - sensible, 0.0)
    rec[REC_COIL_SENSIBLE] = sensible
    rec[REC_LATENT] = latent
    rec[REC_DX_RUNTIME] = rtf
    cool = consts[C_COOL_SCALE] * p_dx
    # The evaporative condenser's basin heater: capacity in W/K below its setpoint, while the
    # compressor is off (EnergyPlus).
    cool += consts[C_BASIN_W] * max(consts[C_BASIN_SP] - t_out, 0.0) * (1.0 - rtf)
    ahu_heat = rc * v_tot * max(t_coil - t_mix, 0.0) / consts[C_MAIN_EFF]
    total = reheat + ahu_heat + cool + fan_el
    shared = ahu_heat + cool + fan_el
    for z in range(N_Z):
        zp = zone_power(_reheat(q, z, consts), consts[C_AREA + z], shared)
        rec[REC_ZONE_POWER + z] = zp
        rec[REC_ZONE_ENERGY + z] = zp * STEP_KWH_PER_W
    rec[REC_POWER] = total
    rec[REC_ENERGY] = total * STEP_KWH_PER_W
    rec[REC_HEAT] = reheat + ahu_heat
    rec[REC_AHU_HEAT] = ahu_heat
    rec[REC_COOL] = cool
    rec[REC_FAN] = fan_el
    rec[REC_FLOW] = v_tot
    return f, v_tot, latent


@njit(cache=True)
def comfort_and_reward(x, k, ep, rec):
    """Each zone's comfort violation (K outside the band at the step's end, ``x[:5]``) and the
    reward ``−w λ_E P − (1 − w) λ_T mean_z(violation)`` (CLUE paper Eq. 2) from the record's
    power; writes both terms."""
    lo, hi = ep[k, EP_COMFORT], ep[k, EP_COMFORT + 1]
    viol = 0.0
    for z in range(N_Z):
        v = max(lo - x[z], 0.0) + max(x[z] - hi, 0.0)
        if v < 1e-9:  # a zone held exactly on a band edge by its thermostat: round-off only
            v = 0.0
        rec[REC_VIOLATION + z] = v
        viol += v
    w, lam_e, lam_t = ep[k, EP_ENERGY_WEIGHT], ep[k, EP_LAMBDA_E], ep[k, EP_LAMBDA_T]
    e_term = -w * lam_e * rec[REC_POWER]
    c_term = -(1.0 - w) * lam_t * viol / N_Z
    rec[REC_REWARD] = e_term + c_term
    rec[REC_ENERGY_TERM] = e_term
    rec[REC_COMFORT_TERM] = c_term
