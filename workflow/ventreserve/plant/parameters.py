"""Plant parameter sets, built from config and from the cell-parameter file.

Parameters may be floats or numpy arrays of shape (batch,) so that perturbation
studies (gain study, robustness cases) run as one batch.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields, replace
from pathlib import Path


from . import battery


@dataclass(frozen=True)
class CompressorMap:
    t_amb_c: tuple
    cop: tuple
    p_max_w: tuple


@dataclass(frozen=True)
class CabinParams:
    volume_m3: float
    heat_capacity_j_per_k: float
    ua_w_per_k: float
    solar_air_area_m2: float
    occupant_sensible_w: float
    occupants: float
    co2_generation_m3_per_s_per_person: float
    fresh_air_max_m3_per_s: float
    air_density_kg_per_m3: float
    air_cp_j_per_kg_k: float
    outdoor_co2_ppm: float
    trim_heat_capacity_j_per_k: float
    solar_trim_area_m2: float
    h_trim_air_w_per_k: float
    h_trim_amb_w_per_k: float
    operative_air_weight: float


@dataclass(frozen=True)
class PackParams:
    heat_capacity_j_per_k: float
    ha_w_per_k: float
    r0_ohm: float
    r0_temp_coeff_per_k: float
    r0_reference_c: float
    voltage_v: float


@dataclass(frozen=True)
class AllocationParams:
    k_cab_w_per_k: float
    k_bat_w_per_k: float
    t_cab_set_c: float
    t_bat_set_c: float
    decoupled_battery_capacity_w: float
    # Operative-temperature target of the cabin loop (control.setpoints.t_op_set_c). When
    # given, the air set-point is load-compensated (cabin.air_target_c) inside the air range
    # below; when None the loop holds the fixed air set-point t_cab_set_c.
    t_op_set_c: float | None = None
    t_cab_air_min_c: float = float("-inf")
    t_cab_air_max_c: float = float("inf")


@dataclass(frozen=True)
class PlantParams:
    dt_s: float
    maps: CompressorMap
    cabin: CabinParams
    pack: PackParams
    allocation: AllocationParams
    cell: dict  # the cell values and where they came from (for provenance)

    def with_allocation(self, **changes) -> "PlantParams":
        return replace(self, allocation=replace(self.allocation, **changes))

    def with_fixed_air_set_point(self, t_cab_set_c) -> "PlantParams":
        """The same plant with the cabin loop holding the AIR at ``t_cab_set_c`` (no operative
        compensation), e.g. pre-cooling while parked. Changing ``t_cab_set_c`` alone does
        nothing while ``t_op_set_c`` is set."""
        return self.with_allocation(t_op_set_c=None, t_cab_set_c=t_cab_set_c)

    def with_cabin(self, **changes) -> "PlantParams":
        return replace(self, cabin=replace(self.cabin, **changes))

    def with_pack(self, **changes) -> "PlantParams":
        return replace(self, pack=replace(self.pack, **changes))

    def scaled(self, scales: dict | None) -> "PlantParams":
        """The plant with parameters scaled: ``{"pack.r0_ohm": 1.1, "maps.cop": 0.8, ...}``
        (multiplicative; a map is scaled at every point). Used by the robustness cases and
        the mechanism variants."""
        plant = self
        for key, factor in (scales or {}).items():
            group, name = key.split(".", 1)
            if group == "maps":
                m = plant.maps
                plant = replace(plant, maps=replace(m, **{name: tuple(float(v) * factor for v in getattr(m, name))}))
            elif group in ("cabin", "pack", "allocation"):
                sub = getattr(plant, group)
                plant = replace(plant, **{group: replace(sub, **{name: getattr(sub, name) * factor})})
            else:
                raise ValueError(f"unknown plant parameter group {group!r} in {key!r}")
        return plant


REQUIRED_CELL_KEYS = ("c_j_per_k", "ha_w_per_k", "r0_ohm")


def read_cell_params(path) -> dict:
    """Read the cell thermal parameters (C, hA, R0) from a JSON file, with a clear error."""
    path = Path(path)
    try:
        cell = json.loads(path.read_text())
    except FileNotFoundError as exc:
        raise FileNotFoundError(f"cell parameter file {path} does not exist") from exc
    except json.JSONDecodeError as exc:
        raise ValueError(f"cell parameter file {path} is not valid JSON: {exc}") from exc
    missing = [k for k in REQUIRED_CELL_KEYS if k not in cell]
    if missing:
        raise ValueError(f"cell parameter file {path} lacks {', '.join(missing)}")
    for key in REQUIRED_CELL_KEYS:
        if not float(cell[key]) > 0:
            raise ValueError(f"cell parameter {key} in {path} must be positive, got {cell[key]!r}")
    cell = dict(cell)
    cell.setdefault("data_origin", "user")
    cell["path"] = str(path)
    return cell


def _pick(cls, mapping: dict):
    names = {f.name for f in fields(cls)}
    return cls(**{k: v for k, v in mapping.items() if k in names})


def plant_params_from_config(plant_cfg: dict, cell: dict | None = None, t_op_set_c: float | None = None) -> PlantParams:
    """Build :class:`PlantParams` from the ``plant`` section of config.

    ``cell`` overrides the cell file named in config (used by tests and studies).
    ``t_op_set_c`` is the comfort set-point ``control.setpoints.t_op_set_c``: with it the
    cabin loop holds operative temperature (load-compensated air set-point, the paper's
    plant); without it the loop holds the fixed air set-point ``allocation.t_cab_set_c``
    (what the EnergyPlus air thermostat models; the FMU implements both modes). Use
    :func:`plant_params` to build the paper's plant from the whole config.
    """
    bat_cfg = plant_cfg["battery"]
    if cell is None:
        cell = read_cell_params(bat_cfg["cell_params_file"])
    n_cells = bat_cfg["n_series"] * bat_cfg["n_parallel"]
    pack = PackParams(
        heat_capacity_j_per_k=battery.pack_heat_capacity_j_per_k(
            float(cell["c_j_per_k"]), n_cells, bat_cfg["thermal_mass_factor"]
        ),
        ha_w_per_k=battery.pack_ha_w_per_k(float(cell["ha_w_per_k"]), n_cells, bat_cfg["exposed_ha_fraction"]),
        r0_ohm=battery.pack_r0_ohm(float(cell["r0_ohm"]), bat_cfg["n_series"], bat_cfg["n_parallel"]),
        r0_temp_coeff_per_k=bat_cfg["r0_temp_coeff_per_k"],
        r0_reference_c=bat_cfg["r0_reference_c"],
        voltage_v=bat_cfg["n_series"] * bat_cfg["nominal_cell_voltage_v"],
    )
    alloc_cfg = plant_cfg["allocation"]
    if alloc_cfg.get("t_cab_air_min_c", float("-inf")) > alloc_cfg.get("t_cab_air_max_c", float("inf")):
        raise ValueError(f"plant.allocation.t_cab_air_min_c ({alloc_cfg['t_cab_air_min_c']}) is above "
                         f"t_cab_air_max_c ({alloc_cfg['t_cab_air_max_c']})")
    maps_cfg = plant_cfg["maps"]
    maps = CompressorMap(
        t_amb_c=tuple(maps_cfg["t_amb_c"]), cop=tuple(maps_cfg["cop"]), p_max_w=tuple(maps_cfg["p_max_w"])
    )
    return PlantParams(
        dt_s=float(plant_cfg["dt_s"]),
        maps=maps,
        cabin=_pick(CabinParams, plant_cfg["cabin"]),
        pack=pack,
        allocation=_pick(AllocationParams, {**alloc_cfg, "t_op_set_c": t_op_set_c}),
        cell=cell,
    )


def plant_params(config: dict, cell: dict | None = None) -> PlantParams:
    """The paper's plant from the whole config: the ``plant`` section and the comfort
    set-point ``control.setpoints.t_op_set_c`` the cabin loop holds (one key, shared with
    the controller)."""
    try:
        t_op_set_c = float(config["control"]["setpoints"]["t_op_set_c"])
    except KeyError as exc:
        raise KeyError("config lacks control.setpoints.t_op_set_c, the cabin loop's operative target") from exc
    return plant_params_from_config(config["plant"], cell=cell, t_op_set_c=t_op_set_c)
