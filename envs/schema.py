"""The world's data layouts, each declared once: the arrays the numba kernel reads and writes.

A numba kernel indexes flat float arrays by integer offsets; people (and the tests) need names.
Each array's fields are declared here once, as ordered ``(name, size)`` pairs; everything else is
generated from the declaration:

* the integer offsets the kernel uses (``envs.kernel.REC_*``, ``EP_*``, ``C_*`` and
  ``envs.dx_coil.D_*`` are ``Schema.offset(name)`` of these declarations, module-level ints that
  numba freezes when it compiles),
* filling an array by name (:meth:`Schema.pack`, :meth:`Schema.pack_rows`): every field present,
  of its width, and nothing else, or a ``ValueError`` that names the field,
* reading by name (:meth:`Schema.get`, :meth:`Schema.span`).

The arrays:

* :data:`RECORD` ``(N_REC,)``: what the kernel writes for each step (powers, the reward and its
  terms, the applied setpoints, the zone temperatures, ...);
* :data:`EPISODE` ``(n_steps, EP_COLS)``: the per-step exogenous table of one episode;
* :data:`CONSTANTS` ``(CONST_COLS,)``: the plant's constants, with the DX coil's block
  :data:`DX` inside it;
* :data:`STEP_INFO`: the ``info`` keys a step reports, each the name of a record or episode field.

numba caches compiled kernels per source file, and a change here does not touch the kernel's
file: :data:`DIGEST` is a hash of every declaration, and the compiled modules hold the digest
they were written against (``envs.kernel.SCHEMA_DIGEST``), so a change here fails at import
until those modules are edited, which makes numba recompile them (never stale offsets).
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

N_ZONES = 5


class Schema:
    """Named fields of a flat float array, in order; offsets follow from the sizes.

    Args:
        name: what the array is (for error messages), e.g. ``"episode table"``.
        fields: ``((name, size), ...)`` in array order; names unique, sizes ≥ 1.
    """

    def __init__(self, name: str, fields: tuple[tuple[str, int], ...]) -> None:
        names = [f for f, _ in fields]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: field names repeat: {names}")
        if any(not isinstance(s, int) or s < 1 for _, s in fields):
            raise ValueError(f"{name}: field sizes must be integers >= 1: {fields}")
        self.name = name
        self.fields = tuple(fields)
        self._offset: dict[str, int] = {}
        self._size: dict[str, int] = dict(fields)
        at = 0
        for f, s in fields:
            self._offset[f] = at
            at += s
        #: the array's length (its last axis)
        self.width = at

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f for f, _ in self.fields)

    def _check(self, field: str) -> None:
        if field not in self._size:
            raise KeyError(f"{self.name} has no field {field!r}; its fields: {list(self.names)}")

    def offset(self, field: str) -> int:
        """The first index of ``field``."""
        self._check(field)
        return self._offset[field]

    def size(self, field: str) -> int:
        """The number of values of ``field``."""
        self._check(field)
        return self._size[field]

    def span(self, field: str) -> slice:
        """``field``'s index range (also for a field of size 1)."""
        at = self.offset(field)
        return slice(at, at + self._size[field])

    def index(self, field: str) -> int | slice:
        """``field``'s index on the last axis: an int for a size-1 field, else its slice."""
        return self.offset(field) if self._size[field] == 1 else self.span(field)

    def get(self, array: np.ndarray, field: str) -> np.ndarray:
        """A view of ``field`` in ``array`` ``(..., width)``: ``(...)`` for a size-1 field, else
        ``(..., size)``."""
        array = np.asarray(array)
        if array.shape[-1:] != (self.width,):
            raise ValueError(
                f"{self.name} arrays have last dimension {self.width}, got shape {array.shape}"
            )
        return array[..., self.index(field)]

    def zeros(self, rows: int | None = None) -> np.ndarray:
        """A zero array ``(width,)``, or ``(rows, width)``."""
        return np.zeros(self.width if rows is None else (rows, self.width))

    def _checked_names(self, values: Mapping[str, object]) -> None:
        missing = [f for f in self.names if f not in values]
        extra = [f for f in values if f not in self._size]
        if missing or extra:
            raise ValueError(
                f"{self.name}: "
                + "; ".join(
                    part
                    for part in (
                        f"missing fields {missing}" if missing else "",
                        f"unknown fields {extra}" if extra else "",
                    )
                    if part
                )
                + f"; give exactly its fields {list(self.names)}"
            )

    def pack(self, values: Mapping[str, ArrayLike]) -> np.ndarray:
        """A ``(width,)`` float array from one value per field (a scalar for size 1, else
        ``(size,)``).

        Raises:
            ValueError: a field is missing, unknown or of the wrong size.
        """
        self._checked_names(values)
        out = np.empty(self.width)
        for f, s in self.fields:
            v = np.asarray(values[f], dtype=float)
            if not (v.shape == (s,) or (s == 1 and v.shape == ())):
                raise ValueError(f"{self.name} field {f!r} takes {s} value(s), got shape {v.shape}")
            out[self.span(f)] = v
        return out

    def pack_rows(self, columns: Mapping[str, ArrayLike], rows: int) -> np.ndarray:
        """A C-contiguous ``(rows, width)`` float array from one column block per field:
        ``(rows, size)``, or ``(rows,)`` or a scalar (the same every row) for a size-1 field.

        Raises:
            ValueError: a field is missing, unknown or of the wrong shape.
        """
        self._checked_names(columns)
        out = np.empty((rows, self.width))
        for f, s in self.fields:
            v = np.asarray(columns[f], dtype=float)
            ok = v.shape == (rows, s) or (s == 1 and v.shape in ((rows,), ()))
            if not ok:
                want = f"({rows}, {s})" + (f", ({rows},) or a scalar" if s == 1 else "")
                raise ValueError(
                    f"{self.name} field {f!r} must have shape {want}, got shape {v.shape}"
                )
            out[:, self.index(f)] = v
        return out

    def __repr__(self) -> str:
        return f"Schema({self.name!r}, width={self.width}, fields={list(self.names)})"


#: The per-step record the kernel writes, ``(N_REC,)``; W, °C, kWh unless said.
RECORD = Schema(
    "step record",
    (
        ("power", 1),  # HVAC electric power
        ("heat", 1),  # heating power (terminal reheat + the air handler's coil)
        ("cool", 1),  # cooling power (DX coil + basin heater)
        ("fan", 1),  # fan power
        ("ahu_heat", 1),  # the air handler's electric coil
        ("zone_power", N_ZONES),  # each zone's reheat plus its floor-area share of the rest
        ("violation", N_ZONES),  # K outside the comfort band at the step's end
        ("q_hvac", N_ZONES),  # heat into each zone's air (+ heating / − cooling)
        ("reward", 1),
        ("energy_term", 1),
        ("comfort_term", 1),
        ("q_people", N_ZONES),  # occupants' sensible heat (for the energy balance)
        ("q_infil", N_ZONES),  # infiltration heat
        ("hsp", N_ZONES),  # the applied heating setpoints
        ("csp", N_ZONES),  # the applied cooling setpoints
        ("temp", N_ZONES),  # zone air temperature at the step's end
        ("conflicts", 1),  # zones whose heating setpoint exceeded the cooling one
        ("energy", 1),  # kWh this step
        ("zone_energy", N_ZONES),  # kWh
        ("flow", 1),  # supply air flow, m³/s
        ("supply", 1),  # supply air temperature (SetpointManager:Warmest)
        ("latent", 1),  # latent load on the DX coil
        ("humidity", 1),  # indoor humidity ratio (return air) at the step's end, kg/kg
        ("dx_runtime", 1),  # DX coil runtime fraction
        ("coil_sensible", 1),  # sensible load on the DX coil
        ("t_return", 1),  # return air temperature (the plenum air, into the mixing box)
        ("q_return", 1),  # heat the return air gives the plenum node (its surfaces)
        ("q_min_air", N_ZONES),  # heat of the terminals' outdoor-air-driven extra minimum flow
    ),
)

#: The per-step exogenous table of one episode, ``(n_steps, EP_COLS)``.
EPISODE = Schema(
    "episode table",
    (
        ("w", 12),  # Bd u_exo[k], the exogenous response of the 12 nodes
        ("t_out", 1),  # outdoor dry bulb, °C
        ("g_inf", N_ZONES),  # effective infiltration conductance, W/K
        ("occ", N_ZONES),  # occupants
        ("t_cond", 1),  # DX condenser inlet temperature (evaporatively cooled: ~ wet bulb), °C
        ("oa", 1),  # minimum outdoor-air flow (design × Min OA Sched), m³/s
        ("comfort", 2),  # comfort band (low, high), °C
        ("energy_weight", 1),  # w of the reward
        ("lambda_e", 1),  # λ_E, 1/W
        ("lambda_t", 1),  # λ_T, 1/K
        ("w_out", 1),  # outdoor humidity ratio, kg/kg
        ("pressure", 1),  # station pressure, Pa
        ("l_return", 1),  # the lights' return-air heat (into the plenum air), W
        ("oa_zone", N_ZONES),  # each VAV terminal's outdoor-air requirement, m³/s
        ("fan_volume", 1),  # fan volume per model flow: RHO_AIR / the site's standard density
    ),
)

#: The DX coil's block of the plant constants (see :mod:`envs.dx_coil`).
DX = Schema(
    "DX coil constants",
    (
        ("cap_hs", 1),  # rated total capacity, high speed, W
        ("cap_ls", 1),  # low speed, W
        ("cop_hs", 1),
        ("cop_ls", 1),
        ("v_rated", 1),  # rated flow, m³/s
        ("a0_hs", 1),  # bypass constants A₀ (kg/s)
        ("a0_ls", 1),
        ("capft_hs", 6),  # biquadratic curves of (entering wet bulb, condenser inlet)
        ("capft_ls", 6),
        ("eirft_hs", 6),
        ("eirft_ls", 6),
        ("x_range", 2),  # the curves' wet-bulb range
        ("y_range", 2),  # their condenser-temperature range
        ("capff", 4),  # cubic of the flow fraction
        ("eirff", 4),
        ("ff_range", 2),
        ("plf", 3),  # part-load fraction, quadratic
        ("moisture_mass", 1),  # kg of air whose humidity the state holds
        ("rho", 1),  # kg/m³
        ("hs_scale", 1),  # calibrated factor on the high-speed electric input
    ),
)

#: The plant's constants, ``(CONST_COLS,)``.
CONSTANTS = Schema(
    "plant constants",
    (
        ("people", 3),  # occupants' sensible polynomial c0, c1, c2
        ("rad", N_ZONES),  # occupants' radiant fraction (to the mass)
        ("cap_h", N_ZONES),  # heating capacity, W
        ("cap_c", N_ZONES),  # cooling capacity at the design cooling setpoint, W
        ("v_min", N_ZONES),  # VAV minimum flow, m³/s
        ("area", N_ZONES),  # floor-area fractions
        ("ts", 1),  # warmest supply air, °C
        ("rhocp", 1),  # ρc of air, J/(m³K)
        ("econ_lo", 1),  # economizer dry-bulb limits, °C
        ("econ_hi", 1),
        ("fan_w", 1),  # fan design power, W
        ("v_design", 1),  # design flow, m³/s
        ("fan_c", 4),  # fan part-load curve c1..c4
        ("fan_min", 1),  # fan minimum flow fraction
        ("reheat_eff", 1),  # terminal reheat coil efficiency
        ("main_eff", 1),  # the air handler's heating coil efficiency
        ("basin_w", 1),  # basin heater, W/K
        ("basin_sp", 1),  # basin heater setpoint, °C
        ("cool_scale", 1),  # calibrated DX load factor
        ("ts_min", 1),  # Warmest's minimum supply air, °C
        ("fan_air", 1),  # share of the fan's heat into the air
        ("v_max", N_ZONES),  # VAV maximum flow, m³/s
        ("activity", 1),  # occupants' total heat, W/person
        ("rho_hfg", 1),  # ρ·h_fg of water, J/m³
        ("dx", DX.width),  # the DX coil and the moisture balance (:data:`DX`)
        ("plenum_g", 1),  # plenum air to its surfaces (convection), W/K
        ("plenum_cap", 1),  # the plenum node's heat capacity, J/K
        ("air_cap", N_ZONES),  # the zone air nodes' heat capacities, J/K
    ),
)

#: The ``info`` of a step, in its order: key -> (the array it comes from, its field, index in
#: the field or None for all of it). Size-1 fields and indexed entries give numpy scalars, the
#: others views of the record row. Entries from ``None`` are the env's own (its calendar and
#: counters), passed by name to :meth:`envs.simulator.StepInfo.row`.
STEP_INFO: tuple[tuple[str, Schema | None, str, int | None], ...] = (
    ("timestamp", None, "timestamp", None),
    ("step", None, "step", None),
    ("zone_temperature", RECORD, "temp", None),
    ("outdoor_temperature", EPISODE, "t_out", None),
    ("heating_setpoint", RECORD, "hsp", None),
    ("cooling_setpoint", RECORD, "csp", None),
    ("power_w", RECORD, "power", None),
    ("energy_kwh", RECORD, "energy", None),
    ("zone_power_w", RECORD, "zone_power", None),
    ("zone_energy_kwh", RECORD, "zone_energy", None),
    ("heating_power_w", RECORD, "heat", None),
    ("cooling_power_w", RECORD, "cool", None),
    ("ahu_heating_power_w", RECORD, "ahu_heat", None),
    ("fan_power_w", RECORD, "fan", None),
    ("zone_hvac_heat_w", RECORD, "q_hvac", None),
    ("comfort_violation", RECORD, "violation", None),
    ("occupied", None, "occupied", None),
    ("comfort_low", EPISODE, "comfort", 0),
    ("comfort_high", EPISODE, "comfort", 1),
    ("energy_weight", EPISODE, "energy_weight", None),
    ("energy_term", RECORD, "energy_term", None),
    ("comfort_term", RECORD, "comfort_term", None),
    ("clipped_actions", None, "clipped", None),
    ("clipped_actions_total", None, "clipped_total", None),
    ("setpoint_conflicts", None, "conflicts", None),  # int(the record's field)
)


def info_index(schema: Schema, field: str, item: int | None) -> int | slice:
    """The last-axis index of one :data:`STEP_INFO` entry in its array."""
    return schema.index(field) if item is None else schema.offset(field) + item


def _digest() -> str:
    text = repr([(s.name, s.fields) for s in (RECORD, EPISODE, DX, CONSTANTS)])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: A hash of the kernel arrays' declarations (see the module docstring).
DIGEST = _digest()


def check_compiled_against(module: str, digest: str) -> None:
    """Raise ``ImportError`` if ``module``'s compiled kernels were written for other layouts.

    Args:
        module: the numba module's name (``envs.kernel``, ``envs.dx_coil``).
        digest: the ``SCHEMA_DIGEST`` written in that module.
    """
    if digest != DIGEST:
        raise ImportError(
            f"envs.schema's array declarations changed (digest {DIGEST}) since {module} was "
            f"written against them ({digest}): check {module}'s use of the offsets, then set "
            f"SCHEMA_DIGEST = {DIGEST!r} there; editing it also makes numba recompile its "
            "cached kernels"
        )
