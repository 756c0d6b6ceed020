"""Derive the RC building data file from an EnergyPlus epJSON.

Usage::

    python -m envs.derive.derive_building ../shared/data/buildings/5ZoneAutoDXVAV.epJSON \
        --out envs/buildings/five_zone.toml

What is taken from the file (each number is written with its source as a TOML comment):
geometry (zone floor areas, volumes, wall/window/door areas and outward azimuths, interior
walls between zones, ceilings to the plenum, the roof), constructions (layer resistances and
heat capacities), window optics (from the glazing layers), people / lights / equipment and their
heat fractions, infiltration, schedules, ground temperatures, HVAC efficiencies, fan curve,
sizing factors and design days.

Simplifications (stated so another building can be brought in the same way):

* Film resistances are ISO 6946's (inside 0.13 walls, 0.10 up, 0.17 down; outside 0.04 m²K/W),
  not EnergyPlus's dynamic convection; calibration (issue #4) corrects the lumped result.
* Window centre-of-glass U from layer resistances with a gap conductance of radiation plus
  still-air conduction; SHGC = system transmittance + inward-flowing share of absorption.
* HVAC capacities: EnergyPlus autosizes from the design days with ``Sizing:Parameters`` 1.3.
  We size each zone by a steady-state load at the same design days times 1.3: heating from
  conduction + infiltration at the heating design dry bulb; cooling from conduction at the
  cooling design maximum, peak solar (SHGC × 600 W/m² on every window) and full internal gains.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
from pathlib import Path

from envs.schedules import parse_compact, schedule_to_dict

CP_AIR = 1006.0  # J/(kg K)
R_SE = 0.04
R_SI_WALL, R_SI_UP, R_SI_DOWN = 0.13, 0.10, 0.17
# SurfaceConvectionAlgorithm:Inside Simple (EnergyPlus ConvectionCoefficients), W/(m²K)
H_SIMPLE_VERTICAL, H_SIMPLE_ENHANCED, H_SIMPLE_REDUCED = 3.076, 4.040, 0.948
# SurfaceConvectionAlgorithm:Outside SimpleCombined (EnergyPlus CalcASHRAESimpleExtConvCoeff):
# h = D + E V + F V² W/(m²K) at the local wind V, per roughness; radiation included, no sky term.
SIMPLE_COMBINED = {
    "VeryRough": (11.58, 5.894, 0.0),
    "Rough": (12.49, 4.065, 0.028),
    "MediumRough": (10.79, 4.192, 0.0),
    "MediumSmooth": (8.23, 4.0, -0.057),
    "Smooth": (10.22, 3.1, 0.0),
    "VerySmooth": (8.23, 3.33, -0.036),
}
SIGMA = 5.67e-8
ZONES = ("SPACE1-1", "SPACE2-1", "SPACE3-1", "SPACE4-1", "SPACE5-1")
PLENUM = "PLENUM-1"
SCHEDULES = ("OCCUPY-1", "LIGHTS-1", "EQUIP-1", "INFIL-SCH", "Min OA Sched")


def _polygon(surface: dict) -> list[tuple[float, float, float]]:
    if "vertices" in surface:
        return [
            (v["vertex_x_coordinate"], v["vertex_y_coordinate"], v["vertex_z_coordinate"])
            for v in surface["vertices"]
        ]
    n = surface["number_of_vertices"]
    return [tuple(surface[f"vertex_{i}_{a}_coordinate"] for a in "xyz") for i in range(1, n + 1)]


def _area_normal(poly: list[tuple[float, float, float]]) -> tuple[float, tuple[float, ...]]:
    """Area and unit outward normal (EnergyPlus counter-clockwise vertex order)."""
    nx = ny = nz = 0.0
    for i, (x1, y1, z1) in enumerate(poly):
        x2, y2, z2 = poly[(i + 1) % len(poly)]
        nx += (y1 - y2) * (z1 + z2)
        ny += (z1 - z2) * (x1 + x2)
        nz += (x1 - x2) * (y1 + y2)
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    return norm / 2.0, (nx / norm, ny / norm, nz / norm)


def _azimuth(normal: tuple[float, ...], north_axis: float) -> float:
    """Compass azimuth (° clockwise from true north) of a vertical surface's outward normal."""
    building = math.degrees(math.atan2(normal[0], normal[1])) % 360.0
    return round((building + north_axis) % 360.0, 2)


def _layers(ep: dict, construction: str) -> list[dict]:
    c = ep["Construction"][construction]
    names = [c["outside_layer"]] + [c[f"layer_{i}"] for i in range(2, 11) if f"layer_{i}" in c]
    out = []
    for n in names:
        for kind in ("Material", "Material:NoMass", "Material:AirGap"):
            if n in ep.get(kind, {}):
                m = ep[kind][n]
                if kind == "Material":
                    out.append(
                        {
                            "name": n,
                            "R": m["thickness"] / m["conductivity"],
                            "C": m["density"] * m["specific_heat"] * m["thickness"],
                        }
                    )
                else:
                    out.append({"name": n, "R": m["thermal_resistance"], "C": 0.0})
    return out


def _glazing(ep: dict, construction: str) -> dict:
    """Centre-of-glass U, SHGC and normal solar transmittance of a window construction."""
    c = ep["Construction"][construction]
    names = [c["outside_layer"]] + [c[f"layer_{i}"] for i in range(2, 11) if f"layer_{i}" in c]
    glass = [ep["WindowMaterial:Glazing"][n] for n in names if n in ep["WindowMaterial:Glazing"]]
    gaps = [ep["WindowMaterial:Gas"][n] for n in names if n in ep["WindowMaterial:Gas"]]
    r = R_SE + R_SI_WALL + sum(g["thickness"] / g["conductivity"] for g in glass)
    for gap in gaps:
        e1 = glass[0]["back_side_infrared_hemispherical_emissivity"]
        e2 = glass[1]["front_side_infrared_hemispherical_emissivity"]
        h_rad = 4 * SIGMA * 283.0**3 / (1 / e1 + 1 / e2 - 1)
        k = 0.0241 if gap["gas_type"] == "Air" else 0.0163
        r += 1.0 / (h_rad + k / gap["thickness"])
    tau = glass[0]["solar_transmittance_at_normal_incidence"]
    absorbed = [1 - tau - glass[0]["front_side_solar_reflectance_at_normal_incidence"]]
    for g in glass[1:]:
        t2, r2 = (
            g["solar_transmittance_at_normal_incidence"],
            g["front_side_solar_reflectance_at_normal_incidence"],
        )
        r1b = glass[0]["back_side_solar_reflectance_at_normal_incidence"]
        arriving = tau / (1 - r1b * r2)
        absorbed.append(arriving * (1 - t2 - r2))
        tau = arriving * t2
    # Inward-flowing fraction of each pane's absorbed solar: its resistance to outside over total.
    inward, r_out = 0.0, R_SE
    r_gap = (r - R_SE - R_SI_WALL) / max(len(glass), 1)
    for a in absorbed:
        inward += a * r_out / r
        r_out += r_gap
    return {
        "u": round(1.0 / r, 3),
        "shgc": round(tau + inward, 3),
        "tau": round(tau, 3),
        "n_panes": len(glass),
    }


def derive(ep: dict) -> dict:
    """The building parameters (a TOML-ready dict with a parallel dict of sources)."""
    north = ep["Building"]["Building"]["north_axis"]
    surfaces = ep["BuildingSurface:Detailed"]
    fen = ep["FenestrationSurface:Detailed"]
    zones: dict[str, dict] = {
        z: {"name": z, "walls": [], "interior": {}, "floor_area": 0.0, "ceiling_area": 0.0}
        for z in ZONES
    }
    plenum = {"roof_area": 0.0, "wall_area": 0.0}
    for name, s in surfaces.items():
        area, normal = _area_normal(_polygon(s))
        z, kind, bc = s["zone_name"], s["surface_type"], s["outside_boundary_condition"]
        if z == PLENUM:
            if kind == "Roof":
                plenum["roof_area"] += area
            elif kind == "Wall" and bc == "Outdoors":
                plenum["wall_area"] += area
            continue
        if kind == "Floor":
            zones[z]["floor_area"] += area
        elif kind == "Ceiling":
            zones[z]["ceiling_area"] += area
        elif kind == "Wall" and bc == "Outdoors":
            windows = [
                dict(
                    name=f,
                    area=_area_normal(_polygon(w))[0],
                    construction=w["construction_name"],
                    type=w["surface_type"],
                    z_top=max(p[2] for p in _polygon(w)),
                    z_bottom=min(p[2] for p in _polygon(w)),
                )
                for f, w in fen.items()
                if w["building_surface_name"] == name
            ]
            zones[z]["walls"].append(
                {
                    "surface": name,
                    "gross_area": area,
                    "azimuth": _azimuth(normal, north),
                    "windows": windows,
                }
            )
        elif kind == "Wall" and bc == "Surface":
            other = surfaces[s["outside_boundary_condition_object"]]["zone_name"]
            zones[z]["interior"][other] = zones[z]["interior"].get(other, 0.0) + area
    return {"north": north, "zones": zones, "plenum": plenum}


# EnergyPlus's wind-speed profile: exponent and boundary-layer thickness per terrain, and the
# weather station's defaults (10 m, "Country" terrain: 0.14, 270 m).
_TERRAIN = {
    "Country": (0.14, 270.0),
    "Suburbs": (0.22, 370.0),
    "City": (0.33, 460.0),
    "Ocean": (0.10, 210.0),
    "Urban": (0.22, 370.0),
}


def _local_wind_factor(ep: dict, height: float) -> float:
    """``V_local / V_met`` at ``height`` m: ``(δ_met/z_met)^a_met (z/δ)^a`` (EnergyPlus)."""
    a, delta = _TERRAIN[ep["Building"]["Building"]["terrain"]]
    a_met, delta_met = _TERRAIN["Country"]
    return round((delta_met / 10.0) ** a_met * (height / delta) ** a, 5)


def _shading(ep: dict, window: dict, wall: str) -> dict:
    """Overhang depth and height above a window's top, from ``Shading:Zone:Detailed``."""
    best = {"depth": 0.0, "gap": 0.0}
    for s in ep.get("Shading:Zone:Detailed", {}).values():
        if s["base_surface_name"] != wall:
            continue
        poly = _polygon(s)
        z = poly[0][2]
        depth = max(abs(p[1]) for p in poly) if abs(poly[0][1]) + abs(poly[1][1]) > 0 else 0.0
        if z >= window["z_top"] and (best["depth"] == 0.0 or z - window["z_top"] < best["gap"]):
            best = {"depth": round(depth, 3), "gap": round(z - window["z_top"], 3)}
    return best


def _toml(value: object) -> str:
    """An inline TOML value (tables as ``{k = v}``; json.dumps is not TOML for tables)."""
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return json.dumps(value)


def build_toml(ep: dict, source_name: str, source_sha: str) -> str:
    """Render the building data file."""
    geo = derive(ep)
    lines: list[str] = []
    w = lines.append
    w(f"# Five-zone RC building parameters, derived from {source_name}")
    w(f"# (sha256 {source_sha}) by `python -m envs.derive.derive_building`.")
    w(
        "# Each number's source is given beside it; calibrated values (issue #4) go in"
        " [calibration]."
    )
    w("")
    w("[meta]")
    w(f'source = "{source_name}"')
    w(f'source_sha256 = "{source_sha}"')
    w(f"north_axis_deg = {geo['north']}  # Building.north_axis")
    w("year = 1991  # RunPeriod.begin_year; Jan 1 1991 is a Tuesday (day_of_week_for_start_day)")
    w("holidays = []  # no RunPeriodControl:SpecialDays; EPW HOLIDAYS line is 'No,0,0,0'")
    w("")
    layers = {
        c: _layers(ep, c) for c in ("WALL-1", "ROOF-1", "FLOOR-SLAB-1", "INT-WALL-1", "CLNG-1")
    }
    w("[constructions]  # R in m²K/W (layers only, films added by the model), C in J/(m²K)")
    for c, ls in layers.items():
        key = c.lower().replace("-", "_")
        w(f"{key}_layers = {json.dumps([layer['name'] for layer in ls])}  # Construction {c}")
        r_values = [round(layer["R"], 5) for layer in ls]
        c_values = [round(layer["C"], 1) for layer in ls]
        w(f"{key}_r = {json.dumps(r_values)}  # thickness/conductivity")
        w(f"{key}_c = {json.dumps(c_values)}  # density*specific_heat*thickness")
    w(f"r_si_wall = {R_SI_WALL}  # ISO 6946 inside film, horizontal heat flow")
    w(f"r_si_up = {R_SI_UP}  # ISO 6946 inside film, upward heat flow")
    w(f"r_si_down = {R_SI_DOWN}  # ISO 6946 inside film, downward heat flow")
    w(f"r_se = {R_SE}  # ISO 6946 outside film (conductances; sol-air uses the h below)")
    algo = next(iter(ep["SurfaceConvectionAlgorithm:Outside"].values()))["algorithm"]
    if algo != "SimpleCombined":
        raise ValueError(
            f"SurfaceConvectionAlgorithm:Outside is {algo!r}; the outside "
            "coefficients are derived for 'SimpleCombined' only"
        )
    for c, key in (("WALL-1", "wall"), ("ROOF-1", "roof")):
        outer = _layers(ep, c)[0]["name"]
        rough = ep["Material"][outer]["roughness"]
        w(
            f"{key}_outside_h = {list(SIMPLE_COMBINED[rough])}  # SurfaceConvectionAlgorithm:"
            f"Outside SimpleCombined, {outer} {rough}: h = D + E V + F V² at the local wind V"
        )
    z_roof = max(
        v["vertex_z_coordinate"]
        for s in ep["BuildingSurface:Detailed"].values()
        if s["surface_type"] == "Roof"
        for v in s["vertices"]
    )
    z_wall = next(iter(ep["Zone"].values()))["ceiling_height"]
    w(
        f"roof_wind_factor = {_local_wind_factor(ep, z_roof)}  # local wind at the roof "
        f"({z_roof} m) over met-station wind"
    )
    w(
        f"plenum_wall_wind_factor = {_local_wind_factor(ep, 0.5 * (z_wall + z_roof))}  # at the "
        "plenum walls' mid-height"
    )
    opaque_abs = {
        c: ep["Material"].get(_layers(ep, c)[0]["name"], {}).get("solar_absorptance", 0.7)
        for c in ("WALL-1", "ROOF-1")
    }
    w(f"wall_solar_absorptance = {opaque_abs['WALL-1']}  # Material WD01 (WALL-1 outside layer)")
    w(f"roof_solar_absorptance = {opaque_abs['ROOF-1']}  # Material RG01 (ROOF-1 outside layer)")
    w("")
    w("[plenum]")
    zone_ep = ep["Zone"]
    w(f"volume = {zone_ep[PLENUM]['volume']}  # Zone PLENUM-1 volume, m³")
    w(f"roof_area = {round(geo['plenum']['roof_area'], 3)}  # TOP-1, m²")
    w(f"wall_area = {round(geo['plenum']['wall_area'], 3)}  # WALL-1P*, m²")
    algo = next(iter(ep["SurfaceConvectionAlgorithm:Inside"].values()))["algorithm"]
    if algo != "Simple":
        raise ValueError(
            f"SurfaceConvectionAlgorithm:Inside is {algo!r}; the plenum air's "
            "convection is derived for 'Simple' only"
        )
    # The plenum air lies between the roof's underside and the ceilings' top faces, so one of
    # the two horizontal faces sees enhanced and the other reduced convection.
    h_conv = (H_SIMPLE_ENHANCED + H_SIMPLE_REDUCED) * geo["plenum"]["roof_area"] + (
        H_SIMPLE_VERTICAL * geo["plenum"]["wall_area"]
    )
    w(
        f"air_convection_w_per_k = {round(h_conv, 2)}  # plenum air to its surfaces: Simple "
        f"inside convection, roof and ceilings {H_SIMPLE_ENHANCED} + {H_SIMPLE_REDUCED}, walls "
        f"{H_SIMPLE_VERTICAL} W/m²K"
    )
    w("")
    people = {p["zone_or_zonelist_or_space_or_spacelist_name"]: p for p in ep["People"].values()}
    lights = {p["zone_or_zonelist_or_space_or_spacelist_name"]: p for p in ep["Lights"].values()}
    equip = {
        p["zone_or_zonelist_or_space_or_spacelist_name"]: p
        for p in ep["ElectricEquipment"].values()
    }
    infil = {
        p["zone_or_zonelist_or_space_or_spacelist_name"]: p
        for p in ep["ZoneInfiltration:DesignFlowRate"].values()
    }
    for z in ZONES:
        g = geo["zones"][z]
        w(f"[[zones]]  # Zone {z}")
        w(f'name = "{z}"')
        w(f"floor_area = {round(g['floor_area'], 3)}  # floor polygon, m²")
        w(f"volume = {zone_ep[z]['volume']}  # Zone.volume, m³")
        w(f"ceiling_height = {zone_ep[z]['ceiling_height']}  # Zone.ceiling_height, m")
        w(f"people = {people[z]['number_of_people']}  # People.number_of_people (OCCUPY-1)")
        w(f"people_radiant_fraction = {people[z]['fraction_radiant']}  # People.fraction_radiant")
        w(f"lights_w = {lights[z]['lighting_level']}  # Lights.lighting_level (LIGHTS-1)")
        w(f"lights_return_air_fraction = {lights[z]['return_air_fraction']}  # to the plenum")
        w(f"lights_radiant_fraction = {lights[z]['fraction_radiant']}  # Lights.fraction_radiant")
        w(f"lights_visible_fraction = {lights[z]['fraction_visible']}  # Lights.fraction_visible")
        w(f"equipment_w = {equip[z]['design_level']}  # ElectricEquipment.design_level (EQUIP-1)")
        w(f"equipment_radiant_fraction = {equip[z]['fraction_radiant']}  # fraction_radiant")
        w(f"infiltration_m3s = {infil[z]['design_flow_rate']}  # design_flow_rate (INFIL-SCH)")
        w(
            f"infiltration_wind_coefficient = {infil[z]['velocity_term_coefficient']}"
            "  # velocity_term_coefficient (constant, temperature, velocity² terms are 0)"
        )
        w(
            f"infiltration_wind_factor = {_local_wind_factor(ep, zone_ep[z]['ceiling_height'] / 2)}"
            "  # EnergyPlus local wind at the zone's centroid height over met-station wind "
            "(Building.terrain, weather-station defaults)"
        )
        ints = {ZONES.index(o) + 1: round(a, 3) for o, a in g["interior"].items()}
        w(
            f"interior_walls = {_toml({str(k): v for k, v in ints.items()})}"
            "  # INT-WALL-1 area to zone n, m²"
        )
        w(f"ceiling_area = {round(g['ceiling_area'], 3)}  # CLNG-1 to the plenum, m²")
        for wall in g["walls"]:
            glazed = sum(x["area"] for x in wall["windows"])
            w(f"[[zones.walls]]  # {wall['surface']}")
            w(f"azimuth = {wall['azimuth']}  # outward normal + north axis, ° from north")
            w(f"opaque_area = {round(wall['gross_area'] - glazed, 3)}  # gross minus windows, m²")
            for win in wall["windows"]:
                opt = _glazing(ep, win["construction"])
                sh = _shading(ep, win, wall["surface"])
                w(f"[[zones.walls.windows]]  # {win['name']} ({win['construction']})")
                w(f"area = {round(win['area'], 3)}  # FenestrationSurface vertices, m²")
                w(f"u = {opt['u']}  # centre-of-glass, from the glazing layers, W/(m²K)")
                w(f"shgc = {opt['shgc']}  # transmittance + inward share of absorptance")
                w(f"n_panes = {opt['n_panes']}")
                w(f"height = {round(win['z_top'] - win['z_bottom'], 3)}  # m")
                w(f"overhang_depth = {sh['depth']}  # Shading:Zone:Detailed above it, m")
                w(f"overhang_gap = {sh['gap']}  # overhang height above window top, m")
        w("")
    w("[schedules]  # Schedule:Compact, as (until hour, value) per day type and date range")
    for name in SCHEDULES:
        s = schedule_to_dict(
            parse_compact(name, [x["field"] for x in ep["Schedule:Compact"][name]["data"]])
        )
        key = name.lower().replace("-", "_").replace(" ", "_")
        w(f"{key} = {_toml(s)}")
    act = ep["Schedule:Compact"]["ActSchd"]["data"][-1]["field"]
    w(f"activity_w_per_person = {act}  # ActSchd")
    w("")
    gt = ep["Site:GroundTemperature:BuildingSurface"]["Site:GroundTemperature:BuildingSurface 1"]
    months = [
        "january",
        "february",
        "march",
        "april",
        "may",
        "june",
        "july",
        "august",
        "september",
        "october",
        "november",
        "december",
    ]
    w("[ground]")
    w(
        f"monthly_temperature = {[gt[f'{m}_ground_temperature'] for m in months]}"
        "  # Site:GroundTemperature:BuildingSurface, °C"
    )
    w("")
    dx = ep["Coil:Cooling:DX:TwoSpeed"]["Main Cooling Coil 1"]
    eir = ep["Curve:Biquadratic"][dx["energy_input_ratio_function_of_temperature_curve_name"]]
    fan = ep["Fan:VariableVolume"]["Supply Fan 1"]
    reheat = ep["Coil:Heating:Electric"]["SPACE1-1 Zone Coil"]["efficiency"]
    sizing = ep["Sizing:Parameters"]["Sizing:Parameters 1"]
    dd = {d["day_type"]: d for d in ep["SizingPeriod:DesignDay"].values()}
    w("[hvac]")
    w(
        f"cooling_cop = {dx['high_speed_gross_rated_cooling_cop']}"
        "  # Coil:Cooling:DX:TwoSpeed high-speed gross rated COP"
    )
    w(
        "cooling_eir_ft = "
        + json.dumps(
            [
                eir[k]
                for k in (
                    "coefficient1_constant",
                    "coefficient2_x",
                    "coefficient3_x_2",
                    "coefficient4_y",
                    "coefficient5_y_2",
                    "coefficient6_x_y",
                )
            ]
        )
        + "  # Curve:Biquadratic "
        + dx["energy_input_ratio_function_of_temperature_curve_name"]
        + " (x: entering wet bulb, y: outdoor temperature)"
    )
    w(f"cooling_eir_ft_y_range = [{eir['minimum_value_of_y']}, {eir['maximum_value_of_y']}]")
    w("entering_wet_bulb = 19.4  # rating condition (AHRI), °C: the curve is evaluated there")
    ls_name = dx["low_speed_energy_input_ratio_function_of_temperature_curve_name"]
    ls = ep["Curve:Biquadratic"][ls_name]
    w(
        f"cooling_cop_low_speed = {dx['low_speed_gross_rated_cooling_cop']}"
        "  # Coil:Cooling:DX:TwoSpeed low-speed gross rated COP (part load runs at low speed)"
    )
    w(
        "cooling_eir_ft_low_speed = "
        + json.dumps(
            [
                ls[k]
                for k in (
                    "coefficient1_constant",
                    "coefficient2_x",
                    "coefficient3_x_2",
                    "coefficient4_y",
                    "coefficient5_y_2",
                    "coefficient6_x_y",
                )
            ]
        )
        + "  # Curve:Biquadratic "
        + ls_name
    )
    curves = ep["Curve:Biquadratic"]
    cap_ft = "total_cooling_capacity_function_of_temperature_curve_name"
    for key, field in (
        ("cooling_cap_ft", cap_ft),
        ("cooling_cap_ft_low_speed", "low_speed_" + cap_ft),
    ):
        cap = curves[dx[field]]
        w(
            f"{key} = "
            + json.dumps(
                [
                    cap[k]
                    for k in (
                        "coefficient1_constant",
                        "coefficient2_x",
                        "coefficient3_x_2",
                        "coefficient4_y",
                        "coefficient5_y_2",
                        "coefficient6_x_y",
                    )
                ]
            )
            + f"  # Curve:Biquadratic {dx[field]}"
        )
    w(
        f"cooling_ft_x_range = [{eir['minimum_value_of_x']}, {eir['maximum_value_of_x']}]"
        "  # entering wet bulb range of the four curves"
    )
    cubic = ep["Curve:Cubic"]
    for key, field in (
        ("cooling_cap_fflow", "total_cooling_capacity_function_of_flow_fraction_curve_name"),
        ("cooling_eir_fflow", "energy_input_ratio_function_of_flow_fraction_curve_name"),
    ):
        c = cubic[dx[field]]
        w(
            f"{key} = "
            + json.dumps(
                [
                    c[k]
                    for k in (
                        "coefficient1_constant",
                        "coefficient2_x",
                        "coefficient3_x_2",
                        "coefficient4_x_3",
                    )
                ]
            )
            + f"  # Curve:Cubic {dx[field]} (high speed)"
        )
    fflow = cubic[dx["total_cooling_capacity_function_of_flow_fraction_curve_name"]]
    w(f"cooling_fflow_range = [{fflow['minimum_value_of_x']}, {fflow['maximum_value_of_x']}]")
    plf_name = dx["part_load_fraction_correlation_curve_name"]
    plf = ep["Curve:Quadratic"][plf_name]
    w(
        "cooling_plf = "
        + json.dumps(
            [plf[k] for k in ("coefficient1_constant", "coefficient2_x", "coefficient3_x_2")]
        )
        + f"  # Curve:Quadratic {plf_name} (low-speed cycling)"
    )
    w(f'condenser_type = "{dx["condenser_type"]}"  # the curves\' y is the condenser inlet')
    w(
        f"evaporative_condenser_effectiveness = "
        f"{dx.get('low_speed_evaporative_condenser_effectiveness', 0.9)}  # field default"
    )
    w(f"heating_efficiency = {reheat}  # Coil:Heating:Electric efficiency (zone reheat coils)")
    w(f"fan_pressure_rise = {fan['pressure_rise']}  # Pa")
    w(f"fan_total_efficiency = {fan['fan_total_efficiency']}")
    w(
        "fan_power_coefficients = "
        + json.dumps([fan[f"fan_power_coefficient_{i}"] for i in range(1, 5)])
    )
    w(f"fan_minimum_flow_fraction = {fan['fan_power_minimum_flow_fraction']}")
    w(
        f"fan_motor_in_airstream_fraction = {fan['motor_in_airstream_fraction']}"
        "  # fan heat into the supply air (after the coils)"
    )
    w("supply_air_delta_t = 11.0  # K, zone 23.9 °C vs 12.8 °C supply: sizes the design flow")
    w(f"sizing_factor_heating = {sizing['heating_sizing_factor']}  # Sizing:Parameters")
    w(f"sizing_factor_cooling = {sizing['cooling_sizing_factor']}  # Sizing:Parameters")
    w(
        f"heating_design_dry_bulb = {dd['WinterDesignDay']['maximum_dry_bulb_temperature']}"
        "  # SizingPeriod:DesignDay heating 99 %"
    )
    w(
        f"cooling_design_dry_bulb = {dd['SummerDesignDay']['maximum_dry_bulb_temperature']}"
        "  # SizingPeriod:DesignDay cooling 1 %"
    )
    w(f"heating_design_wind = {dd['WinterDesignDay']['wind_speed']}  # m/s")
    dsoa = ep["DesignSpecification:OutdoorAir"]
    oa = sum(
        dsoa[f"SZ DSOA {z}"]["outdoor_air_flow_per_person"] * people[z]["number_of_people"]
        + dsoa[f"SZ DSOA {z}"]["outdoor_air_flow_per_zone_floor_area"]
        * geo["zones"][z]["floor_area"]
        for z in ZONES
    )
    oac = ep["Controller:OutdoorAir"]["OA Controller 1"]
    w(
        f"outdoor_air_m3s = {round(oa, 5)}  # DesignSpecification:OutdoorAir SZ DSOA (per person"
        " x people + per m² x floor area), x Min OA Sched"
    )
    term = next(iter(ep["AirTerminal:SingleDuct:VAV:Reheat"].values()))
    tdsoa = dsoa[term["design_specification_outdoor_air_object_name"]]
    tsched = [
        d["field"] for d in ep["Schedule:Compact"][tdsoa["outdoor_air_schedule_name"]]["data"]
    ]
    assert len(tsched) == 4 and tsched[2] == "Until: 24:00", tsched  # a constant schedule
    w(
        f"terminal_oa_per_person = {tdsoa['outdoor_air_flow_per_person']}  # m³/s per person, "
        f"DesignSpecification:OutdoorAir {term['design_specification_outdoor_air_object_name']} "
        "(the VAV terminals' own)"
    )
    w(
        f"terminal_oa_per_area = {tdsoa['outdoor_air_flow_per_zone_floor_area']}  "
        "# m³/(s m²) floor, "
        f"{term['design_specification_outdoor_air_object_name']}"
    )
    w(
        f"terminal_oa_schedule = {tsched[3]}  "
        f"# {tdsoa['outdoor_air_schedule_name']} (constant): the "
        "terminals' minimum flow is at least this OA / the air loop's OA fraction"
    )
    w(
        f"economizer_min_dry_bulb = {oac['economizer_minimum_limit_dry_bulb_temperature']}"
        "  # Controller:OutdoorAir"
    )
    w(
        f"economizer_max_dry_bulb = {oac['economizer_maximum_limit_dry_bulb_temperature']}"
        "  # Controller:OutdoorAir"
    )
    w("design_peak_irradiance = 600.0  # W/m² on every window for cooling sizing (our choice)")
    w("")
    w("[model]  # RC structure choices (not in the epJSON); calibrated in issue #4")
    w("air_capacity_multiplier = 1.0  # ZoneCapacitanceMultiplier:ResearchSpecial default")
    w(
        "sky_temperature_correction = 0.0  # K below outdoor for horizontal surfaces: none, as "
        "SimpleCombined's h is to the outdoor air"
    )
    w("fan_always_on = true  # FanAvailSched is 1 all year")
    return "\n".join(lines) + "\n"


def read_eio_sizing(eio: str) -> dict:
    """EnergyPlus's autosized values (``Component Sizing Information`` lines of eplusout.eio)."""
    found: dict[tuple[str, str], float] = {}
    for line in eio.splitlines():
        if not line.startswith(" Component Sizing Information,"):
            continue
        parts = [x.strip() for x in line.split(",")]
        found[(parts[2].upper(), parts[3])] = float(parts[4])
    try:
        return {
            "zone_max_flow_m3s": [
                found[(f"{z} VAV REHEAT", "Design Size Maximum Air Flow Rate [m3/s]")]
                for z in ZONES
            ],
            "reheat_capacity_w": [
                found[(f"{z} ZONE COIL", "Design Size nominal_capacity [W]")] for z in ZONES
            ],
            "design_flow_m3s": found[("SUPPLY FAN 1", "Design Size maximum_flow_rate [m3/s]")],
            "fan_design_w": found[("SUPPLY FAN 1", "Design Electric Power Consumption [W]")],
            "main_heating_capacity_w": found[
                ("MAIN HEATING COIL 1", "Design Size nominal_capacity [W]")
            ],
            **{
                key: found[("MAIN COOLING COIL 1", f"Design Size {field}")]
                for key, field in (
                    ("dx_capacity_w", "high_speed_gross_rated_total_cooling_capacity [W]"),
                    ("dx_rated_flow_m3s", "high_speed_rated_air_flow_rate [m3/s]"),
                    ("dx_rated_shr", "high_speed_rated_sensible_heat_ratio"),
                    ("dx_capacity_low_speed_w", "low_speed_gross_rated_total_cooling_capacity [W]"),
                    ("dx_rated_flow_low_speed_m3s", "low_speed_rated_air_flow_rate [m3/s]"),
                    ("dx_rated_shr_low_speed", "low_speed_gross_rated_sensible_heat_ratio"),
                )
            },
        }
    except KeyError as missing:
        raise ValueError(
            f"eplusout.eio lacks the sizing line {missing}; pass the .eio of a run of this building"
        ) from None


def sizing_toml(ep: dict, sizing: dict, eio_name: str) -> str:
    """The ``[sizing]`` section: EnergyPlus autosized flows and capacities, and the VAV plant."""
    term = ep["AirTerminal:SingleDuct:VAV:Reheat"]["SPACE1-1 VAV Reheat"]
    warmest = ep["SetpointManager:Warmest"]["Supply Air Temp Manager 1"]
    dx = ep["Coil:Cooling:DX:TwoSpeed"]["Main Cooling Coil 1"]
    main = ep["Coil:Heating:Electric"]["Main heating Coil 1"]
    r = lambda v: [round(x, 5) for x in v] if isinstance(v, list) else round(v, 5)  # noqa: E731
    lines = [
        f"[sizing]  # EnergyPlus autosizing ({eio_name}: Component Sizing Information)",
        f"zone_max_flow_m3s = {r(sizing['zone_max_flow_m3s'])}  # VAV Reheat maximum air flow",
        f"zone_min_flow_fraction = {term['constant_minimum_air_flow_fraction']}"
        "  # AirTerminal constant_minimum_air_flow_fraction",
        f"reheat_capacity_w = {r(sizing['reheat_capacity_w'])}  # zone coils nominal capacity",
        f"design_flow_m3s = {r(sizing['design_flow_m3s'])}  # Supply Fan 1 maximum flow",
        f"fan_design_w = {r(sizing['fan_design_w'])}  # Supply Fan 1 design electric power",
        f"main_heating_capacity_w = {r(sizing['main_heating_capacity_w'])}",
        f"main_heating_efficiency = {main['efficiency']}  # Coil:Heating:Electric Main heating",
        f"supply_air_temperature = {float(warmest['maximum_setpoint_temperature'])}"
        "  # SetpointManager:Warmest maximum (E+ sits there > 95 % of steps)",
        f"supply_air_temperature_min = {float(warmest['minimum_setpoint_temperature'])}"
        "  # SetpointManager:Warmest minimum: bounds the cooling capacity",
        f"dx_capacity_w = {r(sizing['dx_capacity_w'])}  # Main Cooling Coil 1 high-speed gross"
        " rated total capacity",
        f"dx_rated_flow_m3s = {r(sizing['dx_rated_flow_m3s'])}  # high-speed rated air flow",
        f"dx_rated_shr = {r(sizing['dx_rated_shr'])}  # high-speed rated sensible heat ratio",
        f"dx_capacity_low_speed_w = {r(sizing['dx_capacity_low_speed_w'])}  # low-speed gross"
        " rated total capacity",
        f"dx_rated_flow_low_speed_m3s = {r(sizing['dx_rated_flow_low_speed_m3s'])}  # low-speed"
        " rated air flow",
        f"dx_rated_shr_low_speed = {r(sizing['dx_rated_shr_low_speed'])}  # low-speed rated"
        " sensible heat ratio",
        f"basin_heater_w = {dx['basin_heater_capacity']}  # DX coil basin heater capacity, W/K"
        " below its setpoint",
        f"basin_heater_setpoint = {dx['basin_heater_setpoint_temperature']}  # °C",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("epjson", type=Path)
    p.add_argument("--out", type=Path, default=Path("envs/buildings/five_zone.toml"))
    p.add_argument(
        "--eio",
        type=Path,
        required=True,
        help="eplusout.eio of an EnergyPlus run of the epJSON (its autosized flows "
        "and capacities: out/eplusout.eio of envs.energyplus.run_energyplus "
        "with a workdir; envs/buildings/energyplus_sizing/ holds Pittsburgh's)",
    )
    args = p.parse_args(argv)
    raw = args.epjson.read_bytes()
    ep = json.loads(raw)
    text = build_toml(ep, args.epjson.name, hashlib.sha256(raw).hexdigest())
    text += "\n" + sizing_toml(ep, read_eio_sizing(args.eio.read_text()), args.eio.name)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
