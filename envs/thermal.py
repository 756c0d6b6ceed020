"""The RC thermal network of the five-zone building and its exact discretisation.

Nodes (n = 12): zone air 0–4, zone mass 5–9 (floor slab, the zone's half of interior walls and
the inner layers of its exterior walls), plenum 10 (the plenum's surfaces, the roof's inner
wood deck and the plenum walls, with the plenum air's heat capacity; the air itself, the return
air, is a quasi-steady balance of the zones' return air and these surfaces, see
``envs.kernel``), roof 11 (the roof's outer gravel and built-up layers, outside the
insulation).

Conductances (W/K), films per ISO 6946 as in the data file:

* windows and opaque exterior walls: zone air ↔ outdoor air / the facade's sol-air temperature;
* floor slab: mass ↔ zone air (half the concrete, carpet, inside film) and mass ↔ ground (what
  makes the series air → ground path the whole slab's conductance: the mass node also holds the
  interior walls, whose heat must not drain into the ground);
* interior walls: zone air ↔ adjacent zone air (perimeter ↔ core and perimeter ↔ perimeter);
* ceilings: zone air ↔ plenum; plenum walls: plenum ↔ their sol-air temperature;
* roof: roof ↔ roof sol-air (with the sky correction), roof ↔ plenum through the insulation.

Inputs ``u`` (m = 20), held constant over a step (zero-order hold): 0 outdoor dry bulb,
1–5 sol-air temperature of each zone's exterior walls, 6 sol-air of the plenum walls, 7 roof
sol-air, 8 ground, 9–13 heat to zone air (W), 14–18 heat to zone mass (W), 19 heat to the
plenum (W), 20 the VAV supply-air temperature. The VAV terminals' constant minimum flow
(10 % of each zone's EnergyPlus-autosized maximum, the fan runs all year) is a conductance
ρc·V_min from each zone's air to the supply-air temperature; the thermostat's heat rate comes
on top (reheat, or extra cold air). The air returns through the plenum: as its flow changes
every step, the heat it brings the plenum's surfaces is not part of this network but a heat
input to the plenum node (input 19) that the kernel computes (``envs.kernel``, return air).
Continuous model ``C dx/dt = -K x + G u_T + q``; discretised exactly with the
matrix exponential (Van Loan): ``x[k+1] = Ad x[k] + Bd u[k]``. Time-varying parts (infiltration,
the occupants' temperature-dependent sensible heat) enter as heat inputs computed from the
start-of-step state (see :mod:`envs.kernel` for why that stays stable).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm
from threadpoolctl import threadpool_limits

from envs.building import RHO_AIR, Building

RHO_CP_AIR = RHO_AIR * 1006.0  # J/(m³K)
N_ZONES = 5
N_NODES = 12
N_INPUTS = 21
AIR = slice(0, 5)
MASS = slice(5, 10)
PLENUM = 10
ROOF = 11
U_OUT, U_SOLAIR_WALL, U_SOLAIR_PLENUM, U_SOLAIR_ROOF, U_GROUND = 0, 1, 6, 7, 8
U_Q_AIR, U_Q_MASS, U_Q_PLENUM = 9, 14, 19
U_SUPPLY = 20


@dataclass(frozen=True)
class RCNetwork:
    """The continuous-time network.

    Attributes:
        capacity: ``(n,)`` node heat capacities, J/K.
        conductance: ``(n, n)`` symmetric node-to-node conductances, W/K (zero diagonal).
        boundary: ``(n, 6)`` conductances from each node to the 6 temperature inputs
            (outdoor, own-wall sol-air, plenum-wall sol-air, roof sol-air, ground, supply air);
            column 1 means "this zone's wall sol-air" (input 1 + zone index).
        ua_outdoor: ``(5,)`` each zone's conductance to outdoors (windows + walls), W/K.
    """

    capacity: np.ndarray
    conductance: np.ndarray
    boundary: np.ndarray
    ua_outdoor: np.ndarray

    def continuous(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` with ``dx/dt = A x + B u``: ``(n, n)`` and ``(n, m)``."""
        n = N_NODES
        k = np.diag(self.conductance.sum(axis=1) + self.boundary.sum(axis=1)) - self.conductance
        b = np.zeros((n, N_INPUTS))
        b[:, U_OUT] = self.boundary[:, 0]
        for z in range(N_ZONES):
            b[z, U_SOLAIR_WALL + z] = self.boundary[z, 1]
        b[:, U_SOLAIR_PLENUM] = self.boundary[:, 2]
        b[:, U_SOLAIR_ROOF] = self.boundary[:, 3]
        b[:, U_GROUND] = self.boundary[:, 4]
        b[:, U_SUPPLY] = self.boundary[:, 5]
        for z in range(N_ZONES):
            b[z, U_Q_AIR + z] = 1.0
            b[5 + z, U_Q_MASS + z] = 1.0
        b[PLENUM, U_Q_PLENUM] = 1.0
        inv_c = 1.0 / self.capacity
        return -k * inv_c[:, None], b * inv_c[:, None]


def discretize(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation ``(Ad, Bd)`` by the matrix exponential (exact)."""
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a, b
    with single_threaded_blas():
        e = expm(big * dt)
    return e[:n, :n], e[:n, n:]


def single_threaded_blas() -> threadpool_limits:
    """A context in which BLAS runs on one thread.

    A threaded BLAS splits a matrix product differently for each thread count, so its last bits
    depend on ``OMP_NUM_THREADS`` and the machine's cores. The world's matrices (the matrix
    exponential, the exogenous response of an episode) are computed on one thread, so a seed
    gives the same trajectory bit for bit whatever the threading (``tests/envs/test_golden.py``
    replays them under other thread counts); they are small, one-off products.
    """
    return threadpool_limits(limits=1, user_api="blas")


def step_integrals(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``(Sx, Su)`` with ``∫₀^dt x(t) dt = Sx x0 + Su u`` under zero-order hold (Van Loan).

    Used to check the energy balance exactly: boundary heat over a step needs the time integral
    of the node temperatures, not their end values.
    """
    n, m = b.shape
    big = np.zeros((2 * n + m, 2 * n + m))
    big[:n, :n], big[:n, n : n + m] = a, b
    big[n + m :, :n] = np.eye(n)
    with single_threaded_blas():
        e = expm(big * dt)
    return e[n + m :, :n], e[n + m :, n : n + m]


def build_network(b: Building) -> RCNetwork:
    """Assemble the RC network from the building parameters (see the module docstring)."""
    c = b.constructions
    cal = b.calibration
    cap = np.zeros(N_NODES)
    g = np.zeros((N_NODES, N_NODES))
    bnd = np.zeros((N_NODES, 6))
    sz = b.sizing
    wall_r = sum(c["wall_1_r"]) + c["r_se"] + c["r_si_wall"]
    r_int = sum(c["int_wall_1_r"]) + 2 * c["r_si_wall"]
    r_ceiling = sum(c["clng_1_r"]) + c["r_si_up"] + c["r_si_down"]
    r_conc, r_carpet = c["floor_slab_1_r"]
    slab_c = sum(c["floor_slab_1_c"])
    gyp_c = c["int_wall_1_c"][0]
    wall_inner_c = sum(c["wall_1_c"][2:])
    r_si_floor = 0.5 * (c["r_si_up"] + c["r_si_down"])
    ua = np.zeros(N_ZONES)
    for z, zone in enumerate(b.zones):
        cap[z] = (
            RHO_CP_AIR
            * zone.volume
            * b.model["air_capacity_multiplier"]
            * cal["air_capacity_scale"]
        )
        win_ua = sum(w.u * w.area for wall in zone.walls for w in wall.windows)
        opaque = sum(wall.opaque_area for wall in zone.walls)
        bnd[z, 0] = win_ua * cal["window_ua_scale"]
        bnd[z, 1] = opaque / wall_r * cal["wall_ua_scale"]
        ua[z] = bnd[z, 0] + bnd[z, 1]
        bnd[z, 5] = RHO_CP_AIR * zone_max_flows(b)[z] * sz["zone_min_flow_fraction"]
        int_area = sum(zone.interior_walls.values())
        mass = slab_c * zone.floor_area + gyp_c * int_area + wall_inner_c * opaque
        cap[5 + z] = mass * cal["mass_capacity_scale"]
        g_mass = (
            zone.floor_area / (0.5 * r_conc + r_carpet + r_si_floor) + int_area / c["r_si_wall"]
        )
        # The mass node lumps the slab with the interior walls, so half the concrete to the
        # ground would also drain the walls' heat into it: the ground link is chosen so that
        # air -> mass -> ground in series conducts what the slab does (EnergyPlus puts the
        # ground temperature at the concrete's outer face).
        floor_ua = zone.floor_area / (r_conc + r_carpet + r_si_floor)
        bnd[5 + z, 4] = cal["ground_scale"] / (1.0 / floor_ua - 1.0 / g_mass)
        g_mass *= cal["mass_coupling_scale"]
        g[z, 5 + z] = g[5 + z, z] = g_mass
        for other, area in zone.interior_walls.items():
            g[z, other - 1] = area / r_int * cal["interior_scale"]
        g[z, PLENUM] = g[PLENUM, z] = zone.ceiling_area / r_ceiling * cal["ceiling_scale"]
    p = b.plenum
    roof_r, roof_c = c["roof_1_r"], c["roof_1_c"]
    cap[PLENUM] = (
        RHO_CP_AIR * p["volume"] + roof_c[3] * p["roof_area"] + sum(c["wall_1_c"]) * p["wall_area"]
    )
    cap[ROOF] = (roof_c[0] + roof_c[1]) * p["roof_area"]
    bnd[PLENUM, 2] = p["wall_area"] / wall_r
    bnd[ROOF, 3] = p["roof_area"] / (c["r_se"] + roof_r[0] + 0.5 * roof_r[1])
    g_roof = p["roof_area"] / (0.5 * roof_r[1] + roof_r[2] + roof_r[3] + c["r_si_wall"])
    g[PLENUM, ROOF] = g[ROOF, PLENUM] = g_roof * cal["roof_scale"]
    if not np.allclose(g, g.T):
        raise ValueError(
            "interior wall areas are not symmetric between zones; check the "
            "building file's interior_walls tables"
        )
    return RCNetwork(capacity=cap, conductance=g, boundary=bnd, ua_outdoor=ua)


def radiant_to_mass_fraction(b: Building) -> float:
    """Share of a radiant or solar gain that reaches the slab rather than the zone air.

    Such gains land on the floor's surface, a massless node between the inside air film
    (to the air) and the carpet plus half the concrete (to the slab node). Eliminating that
    node splits each gain in proportion to the two conductances; injecting it straight into
    the slab instead would hand most of it to the 20 °C ground behind the slab.
    """
    c = b.constructions
    r_conc, r_carpet = c["floor_slab_1_r"]
    g_air = 2.0 / (c["r_si_up"] + c["r_si_down"])
    g_slab = 1.0 / (0.5 * r_conc + r_carpet)
    return g_slab / (g_air + g_slab) * b.calibration["radiant_mass_scale"]


def people_sensible_w(activity_w: float, zone_temp: np.ndarray) -> np.ndarray:
    """Sensible heat per occupant (W) as EnergyPlus's People object computes it.

    EnergyPlus (``InternalHeatGains``, sensible fraction "Autocalculate") fits the sensible
    gain as a polynomial of the activity level M (W/person) and the zone air temperature T.
    """
    m, t = activity_w, np.asarray(zone_temp, dtype=float)
    return (
        6.461927
        + 0.946892 * m
        + 0.0000255737 * m**2
        + 7.139322 * t
        - 0.0627909 * m * t
        + 0.0000589172 * m**2 * t
        - 0.198550 * t**2
        + 0.000940018 * m * t**2
        - 0.00000149532 * m**2 * t**2
    )


def people_sensible_coefficients(activity_w: float) -> tuple[float, float, float]:
    """``(c0, c1, c2)`` with ``people_sensible_w(M, T) = c0 + c1 T + c2 T²`` (for the kernel)."""
    m = activity_w
    c0 = 6.461927 + 0.946892 * m + 0.0000255737 * m**2
    c1 = 7.139322 - 0.0627909 * m + 0.0000589172 * m**2
    c2 = -0.198550 + 0.000940018 * m - 0.00000149532 * m**2
    return c0, c1, c2


def site_flow_factor(b: Building) -> float:
    """Model volume per EnergyPlus volume: EnergyPlus sizes and meters air by volume at the
    site's standard density (``sizing["air_density"]``, set by :func:`envs.sizing.sized_for_site`),
    the model by volume at :data:`RHO_AIR`; 1 for a building not sized for a site."""
    return b.sizing["air_density"] / RHO_AIR


def zone_max_flows(b: Building) -> np.ndarray:
    """The VAV terminals' maximum flows ``(5,)`` in model volumes (m³/s at :data:`RHO_AIR`)."""
    return np.asarray(b.sizing["zone_max_flow_m3s"], dtype=float) * site_flow_factor(b)


def design_capacities(b: Building, net: RCNetwork) -> tuple[np.ndarray, np.ndarray]:
    """Per-zone heating and cooling capacities (W of heat beyond the minimum-flow supply air).

    Heating: the reheat coils' EnergyPlus-autosized nominal capacity. Cooling: the terminal's
    extra flow (maximum minus minimum) at the coldest supply air the Warmest manager allows,
    against the zone at its 23.9 °C design cooling setpoint (the kernel scales it with the
    step's cooling setpoint, ``envs.kernel.DESIGN_COOLING_SETPOINT``).
    """
    sz = b.sizing
    v_max = zone_max_flows(b)
    heating = np.asarray(sz["reheat_capacity_w"], dtype=float)
    cooling = (
        RHO_CP_AIR
        * v_max
        * (1 - sz["zone_min_flow_fraction"])
        * (23.9 - sz["supply_air_temperature_min"])
    )
    return heating * b.calibration["heating_capacity_scale"], cooling * b.calibration[
        "cooling_capacity_scale"
    ]
