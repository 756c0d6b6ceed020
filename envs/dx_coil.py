"""The two-speed DX cooling coil as EnergyPlus models it (``Coil:Cooling:DX:TwoSpeed``).

Numba-compiled helpers for :mod:`envs.kernel`, and :func:`rated_bypass_constant`, which the
plant computes once. EnergyPlus (``DXCoils::CalcMultiSpeedDXCoil``) evaluates, at the coil's
entering wet bulb ``x`` and condenser inlet temperature ``y``:

* capacity ``Q = Q_rated · CapFT(x, y)`` (times ``CapFFlow`` of the flow fraction at high
  speed) and electric input ``Q · EIRFT(x, y) / COP_rated`` (times ``EIRFFlow``);
* the sensible heat ratio from the apparatus dew point: the coil's bypass factor
  ``BF = exp(−A₀ / ṁ)`` (``A₀`` from the rated SHR) puts the outlet on the line from the inlet
  to the saturated ADP with ``h_ADP = h_in − (Q / ṁ) / (1 − BF)``;
* below the low-speed sensible output the coil cycles at low speed with runtime fraction
  ``PLR / PLF(PLR)``; above it, the two speeds blend linearly (speed ratio, no cycling loss).
  EnergyPlus's blended input sits below this interpolation of its own curves (on its coil
  outputs, Chicago: low-speed steps match to 0.1 %, blended ones need ~0.77 on the high-speed
  input), so the high-speed input carries a calibrated factor, ``dx_high_speed_eir_scale``.

The psychrometrics are the ideal-gas ones (Magnus saturation pressure); the wet bulb is the
adiabatic-saturation temperature of the inlet enthalpy (the small liquid term is dropped).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from envs.schema import DX, check_compiled_against

SCHEMA_DIGEST = "be6037dcfa574ce1"  # envs.schema.DIGEST these kernels were written against
check_compiled_against(__name__, SCHEMA_DIGEST)

CP_DRY, CP_VAPOUR, H_VAPOUR = 1006.0, 1860.0, 2.501e6  # J/(kg K), J/(kg K), J/kg
# Offsets into the DX-coil block of the plant constants (:data:`envs.schema.DX`); numba freezes
# these module-level ints when it compiles.
D_CAP_HS, D_CAP_LS = DX.offset("cap_hs"), DX.offset("cap_ls")
D_COP_HS, D_COP_LS = DX.offset("cop_hs"), DX.offset("cop_ls")
D_V_RATED = DX.offset("v_rated")
D_A0_HS, D_A0_LS = DX.offset("a0_hs"), DX.offset("a0_ls")
D_CAPFT_HS, D_CAPFT_LS = DX.offset("capft_hs"), DX.offset("capft_ls")  # 6 coefficients each
D_EIRFT_HS, D_EIRFT_LS = DX.offset("eirft_hs"), DX.offset("eirft_ls")
D_X_RANGE, D_Y_RANGE = DX.offset("x_range"), DX.offset("y_range")  # 2 each
D_CAPFF, D_EIRFF = DX.offset("capff"), DX.offset("eirff")  # 4 each
D_FF_RANGE, D_PLF = DX.offset("ff_range"), DX.offset("plf")  # 2, 3
D_MOISTURE_MASS = DX.offset("moisture_mass")  # kg of air whose humidity the state holds
D_RHO = DX.offset("rho")  # kg/m³
D_HS_SCALE = DX.offset("hs_scale")  # calibrated factor on the high-speed electric input
DX_COLS = DX.width


@njit(cache=True)
def w_saturation(t, pressure):
    """Saturation humidity ratio (kg/kg) at ``t`` °C and ``pressure`` Pa."""
    p = 610.94 * np.exp(17.625 * t / (t + 243.04))
    return 0.621945 * p / max(pressure - p, 1.0)


@njit(cache=True)
def enthalpy(t, w):
    """Moist-air enthalpy, J per kg of dry air."""
    return CP_DRY * t + w * (H_VAPOUR + CP_VAPOUR * t)


@njit(cache=True)
def t_saturation(h, pressure, t_above):
    """Temperature (°C) of saturated air with enthalpy ``h``: Newton on the saturated enthalpy,
    which is convex and increasing, so from any start ``t_above`` at or above the answer (the
    dry bulb of a state with that enthalpy) it converges monotonically; to < 1e-6 K."""
    t = t_above
    for _ in range(40):
        e = np.exp(17.625 * t / (t + 243.04))
        p = 610.94 * e
        ws = 0.621945 * p / (pressure - p)
        dp = p * 17.625 * 243.04 / ((t + 243.04) * (t + 243.04))
        dws = 0.621945 * pressure * dp / ((pressure - p) * (pressure - p))
        f = CP_DRY * t + ws * (H_VAPOUR + CP_VAPOUR * t) - h
        step = f / (CP_DRY + ws * CP_VAPOUR + (H_VAPOUR + CP_VAPOUR * t) * dws)
        t -= step
        if abs(step) < 1e-6:
            break
    return t


@njit(cache=True)
def _biquadratic(c, x, y):
    return c[0] + c[1] * x + c[2] * x * x + c[3] * y + c[4] * y * y + c[5] * x * y


@njit(cache=True)
def _cubic(c, x):
    return c[0] + c[1] * x + c[2] * x * x + c[3] * x * x * x


@njit(cache=True)
def sensible_heat_ratio(t_in, w_in, m_dot, q_total, a0, pressure):
    """The coil's SHR at full output ``q_total`` (W) with ``m_dot`` kg/s entering at
    (``t_in`` °C, ``w_in``): apparatus dew point and bypass factor (EnergyPlus ``CalcSHR``)."""
    bf = np.exp(-a0 / max(m_dot, 1e-6))
    h_in = enthalpy(t_in, w_in)
    h_adp = h_in - q_total / max(m_dot, 1e-6) / max(1.0 - bf, 1e-6)
    t_adp = t_saturation(h_adp, pressure, t_in)
    w_adp = w_saturation(t_adp, pressure)
    if w_adp >= w_in:
        return 1.0  # dry coil
    shr = (enthalpy(t_in, w_adp) - h_adp) / max(h_in - h_adp, 1e-9)
    return min(max(shr, 0.0), 1.0)


@njit(cache=True)
def dx_coil(t_in, w_in, v, q_sens, t_cond, pressure, dx):
    """Electric input (W), total cooling (W) and runtime fraction of the coil that removes
    ``q_sens`` W of sensible heat from ``v`` m³/s entering at (``t_in`` °C, ``w_in``).

    Args:
        t_cond: condenser inlet temperature, °C.
        dx: ``(DX_COLS,)`` the coil's block of the kernel constants.
    """
    if q_sens <= 0.0:
        return 0.0, 0.0, 0.0
    m_dot = dx[D_RHO] * v
    x = t_saturation(enthalpy(t_in, w_in), pressure, t_in)  # entering wet bulb
    x = min(max(x, dx[D_X_RANGE]), dx[D_X_RANGE + 1])
    y = min(max(t_cond, dx[D_Y_RANGE]), dx[D_Y_RANGE + 1])
    ff = min(max(v / dx[D_V_RATED], dx[D_FF_RANGE]), dx[D_FF_RANGE + 1])
    cap_ls = dx[D_CAP_LS] * _biquadratic(dx[D_CAPFT_LS : D_CAPFT_LS + 6], x, y)
    cap_hs = (
        dx[D_CAP_HS]
        * _biquadratic(dx[D_CAPFT_HS : D_CAPFT_HS + 6], x, y)
        * _cubic(dx[D_CAPFF : D_CAPFF + 4], ff)
    )
    p_ls = cap_ls * _biquadratic(dx[D_EIRFT_LS : D_EIRFT_LS + 6], x, y) / dx[D_COP_LS]
    p_hs = (
        cap_hs
        * _biquadratic(dx[D_EIRFT_HS : D_EIRFT_HS + 6], x, y)
        * _cubic(dx[D_EIRFF : D_EIRFF + 4], ff)
        / dx[D_COP_HS]
        * dx[D_HS_SCALE]
    )
    sens_ls = cap_ls * sensible_heat_ratio(t_in, w_in, m_dot, cap_ls, dx[D_A0_LS], pressure)
    if q_sens <= sens_ls:
        plr = q_sens / sens_ls
        plf = dx[D_PLF] + dx[D_PLF + 1] * plr + dx[D_PLF + 2] * plr * plr
        rtf = min(plr / plf, 1.0)
        return p_ls * rtf, cap_ls * plr, rtf
    sens_hs = cap_hs * sensible_heat_ratio(t_in, w_in, m_dot, cap_hs, dx[D_A0_HS], pressure)
    if q_sens >= sens_hs or sens_hs <= sens_ls:  # beyond full speed: scale the full output
        r = q_sens / sens_hs
        return p_hs * r, cap_hs * r, 1.0
    sr = (q_sens - sens_ls) / (sens_hs - sens_ls)
    return (1.0 - sr) * p_ls + sr * p_hs, (1.0 - sr) * cap_ls + sr * cap_hs, 1.0


def rated_bypass_constant(capacity_w: float, shr: float, flow_m3s: float) -> float:
    """``A₀ = −ln(BF) ṁ`` at the AHRI rating point (26.7 °C dry bulb, 19.4 °C wet bulb,
    101325 Pa), as EnergyPlus's ``CalcCBF`` derives it from the rated capacity and SHR."""
    p, t_in, t_wb = 101325.0, 26.6667, 19.4444
    w_s = w_saturation(t_wb, p)
    w_in = ((2501.0 - 2.326 * t_wb) * w_s - 1.006 * (t_in - t_wb)) / (
        2501.0 + 1.86 * t_in - 4.186 * t_wb
    )
    rho = p / (287.042 * (t_in + 273.15) * (1.0 + 1.607858 * w_in))
    m_dot = rho * flow_m3s
    h_in = enthalpy(t_in, w_in)
    dh = capacity_w / m_dot
    w_out = (h_in - (1.0 - shr) * dh - CP_DRY * t_in) / (H_VAPOUR + CP_VAPOUR * t_in)
    h_out = h_in - dh
    t_out = (h_out - H_VAPOUR * w_out) / (CP_DRY + CP_VAPOUR * w_out)

    # The ADP on the inlet-outlet line extended, t = t_in + s (t_out - t_in): the first s > 1
    # where the line meets saturation (further on it leaves the chart again).
    def supersaturated(s: float) -> bool:
        return w_in + s * (w_out - w_in) > w_saturation(t_in + s * (t_out - t_in), p)

    hi = 1.0
    while not supersaturated(hi):
        hi += 0.01
        if hi > 100.0:
            raise ValueError(
                "rated SHR and capacity give no apparatus dew point; check the "
                "building's dx_rated_shr and dx_capacity_w"
            )
    lo = hi - 0.01
    for _ in range(40):
        s = 0.5 * (lo + hi)
        if supersaturated(s):
            hi = s
        else:
            lo = s
    s = 0.5 * (lo + hi)
    bf = (s - 1.0) / s
    return float(-np.log(bf) * m_dot)
