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
4. Electric power: heating / efficiency, cooling / COP(T_out), fan on its part-load curve,
   outdoor-air (ventilation) load, and the reward terms.
"""

from __future__ import annotations

import numpy as np
from numba import njit

N_Z = 5
# Columns of the per-step record written by the kernel.
REC_POWER, REC_HEAT, REC_COOL, REC_FAN, REC_VENT = 0, 1, 2, 3, 4
REC_ZONE_POWER = 5  # 5 columns
REC_VIOLATION = 10  # 5 columns
REC_Q_HVAC = 15  # 5 columns (W of heat into each zone's air, + heating / − cooling)
REC_REWARD, REC_ENERGY_TERM, REC_COMFORT_TERM = 20, 21, 22
REC_Q_PEOPLE = 23  # 5 columns, sensible occupant heat (W), for the energy balance
REC_Q_INFIL = 28  # 5 columns, infiltration heat (W)
REC_HSP, REC_CSP = 33, 38  # 5 columns each, the applied setpoints
REC_TEMP = 43  # 5 columns, zone air temperature at the step's end
REC_CONFLICTS = 48  # zones whose heating setpoint exceeded the cooling one
N_REC = 49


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
    resolved by setting both to their midpoint (returns the number of such zones)."""
    conflicts = 0
    for z in range(N_Z):
        h, c = action[z], action[N_Z + z]
        if h > c:
            h = c = 0.5 * (h + c)
            conflicts += 1
        hsp[z] = h
        csp[z] = c
    return conflicts


@njit(cache=True)
def step_kernel(x, k, action, ad, w_exo, bq_air, bq_mass, gq, t_out, g_inf, occ, people_c,
                people_rad, cap_h, cap_c, cop, vent, fan, area_frac, comfort, weight, rec):
    """Advance one building one step in place; write the step's record.

    Args:
        x: ``(12,)`` state (°C), updated in place.
        k: step index into the per-step arrays.
        action: ``(10,)`` in-range setpoints [heating 1..5, cooling 1..5] (°C).
        ad: ``(12, 12)``; w_exo: ``(n_steps, 12)`` exogenous response ``Bd u_exo[k]``.
        bq_air, bq_mass: ``(12, 5)`` response to heat into zone air / mass.
        gq: ``(5, 5)`` air rows of ``bq_air``.
        t_out: ``(n_steps,)``; g_inf: ``(n_steps, 5)`` effective infiltration conductance;
        occ: ``(n_steps, 5)`` occupants. people_c: ``(3,)`` sensible polynomial;
        people_rad: ``(5,)`` radiant fraction.
        cap_h, cap_c: ``(5,)``; cop: ``(n_steps,)`` DX COP at the step's outdoor temperature.
        vent: ``(n_steps, 2)`` [outdoor-air conductance ρcV (W/K), economizer lockout flag];
        fan: ``(8,)`` [design W, c1..c4, min flow fraction, 1/(ρc V_design), heating efficiency];
        area_frac: ``(5,)``; comfort: ``(n_steps, 2)`` band; weight: ``(n_steps, 3)``
        [w, λ_E, λ_T]. rec: ``(N_REC,)`` output row.
    """
    hsp = np.empty(N_Z)
    csp = np.empty(N_Z)
    rec[REC_CONFLICTS] = resolve_setpoints(action, hsp, csp)
    q_air = np.empty(N_Z)
    q_mass = np.empty(N_Z)
    for z in range(N_Z):
        rec[REC_HSP + z] = hsp[z]
        rec[REC_CSP + z] = csp[z]
        ta = x[z]
        sens = occ[k, z] * (people_c[0] + people_c[1] * ta + people_c[2] * ta * ta)
        inf = g_inf[k, z] * (t_out[k] - ta)
        rec[REC_Q_PEOPLE + z] = sens
        rec[REC_Q_INFIL + z] = inf
        q_air[z] = (1.0 - people_rad[z]) * sens + inf
        q_mass[z] = people_rad[z] * sens
    n = x.shape[0]
    xf = np.empty(n)
    for i in range(n):
        s = w_exo[k, i]
        for j in range(n):
            s += ad[i, j] * x[j]
        for z in range(N_Z):
            s += bq_air[i, z] * q_air[z] + bq_mass[i, z] * q_mass[z]
        xf[i] = s
    q = np.zeros(N_Z)
    ideal_hvac(xf[:N_Z], gq, hsp, csp, cap_h, cap_c, q)
    for i in range(n):
        s = xf[i]
        for z in range(N_Z):
            s += bq_air[i, z] * q[z]
        x[i] = s
    for z in range(N_Z):
        rec[REC_TEMP + z] = x[z]
    _power_and_reward(x, k, q, t_out, cap_c, cop, vent, fan, area_frac, comfort, weight, rec)


@njit(cache=True)
def _power_and_reward(x, k, q, t_out, cap_c, cop, vent, fan, area_frac, comfort, weight, rec):
    heat_eff = fan[7]
    heat = 0.0
    cool = 0.0
    cool_load = 0.0
    cap_total = 0.0
    t_ret = 0.0
    for z in range(N_Z):
        h = max(q[z], 0.0) / heat_eff
        c = max(-q[z], 0.0) / cop[k]
        heat += h
        cool += c
        cool_load += max(-q[z], 0.0)
        cap_total += cap_c[z]
        rec[REC_ZONE_POWER + z] = h + c
        rec[REC_Q_HVAC + z] = q[z]
        t_ret += area_frac[z] * x[z]
    # Outdoor air (the AHU's minimum OA): heated when colder than return air and below the
    # economizer's low limit, cooled when warmer than return air; free in between.
    load = vent[k, 0] * (t_ret - t_out[k])
    vent_el = 0.0
    if load > 0.0 and vent[k, 1] > 0.5:
        vent_el = load / heat_eff
    elif load < 0.0:
        vent_el = -load / cop[k]
    f = max(cool_load / cap_total, fan[6] * vent[k, 0])
    f = min(max(f, fan[5]), 1.0)
    fan_el = fan[0] * (fan[1] + fan[2] * f + fan[3] * f * f + fan[4] * f * f * f)
    total = heat + cool + vent_el + fan_el
    lo, hi = comfort[k, 0], comfort[k, 1]
    viol = 0.0
    for z in range(N_Z):
        rec[REC_ZONE_POWER + z] += area_frac[z] * (vent_el + fan_el)
        v = max(lo - x[z], 0.0) + max(x[z] - hi, 0.0)
        rec[REC_VIOLATION + z] = v
        viol += v
    w, lam_e, lam_t = weight[k, 0], weight[k, 1], weight[k, 2]
    e_term = -w * lam_e * total
    c_term = -(1.0 - w) * lam_t * viol / N_Z
    rec[REC_POWER] = total
    rec[REC_HEAT] = heat
    rec[REC_COOL] = cool
    rec[REC_FAN] = fan_el
    rec[REC_VENT] = vent_el
    rec[REC_REWARD] = e_term + c_term
    rec[REC_ENERGY_TERM] = e_term
    rec[REC_COMFORT_TERM] = c_term
