"""Reader for the ``sim`` section: how ``--sim`` builds dongles, bodies, the VRPN server, faults.

Real flights ignore this section, but it is validated all the same, so a configuration that
checks clean also runs under ``--sim``. Each fault kind of ``FAULT_KINDS`` names its target
(a vehicle, a radio index or a body) and its parameters here, in one table.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

from swarmctl.config._node import Table, Where, as_int, as_mapping, as_number, as_str, describe
from swarmctl.config._node import suggest as _suggest
from swarmctl.config.schema import (
    FAULT_KINDS,
    FaultConfig,
    SimBodyConfig,
    SimConfig,
    VehicleConfig,
)

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping, Sequence

    from swarmctl.config._sections import ReadRadio

__all__ = ["FAULT_SPECS", "SIM_DECKS", "FaultSpec", "read_decks", "read_faults", "read_sim"]

_SIM_KEYS = (
    "seed",
    "dongle_model",
    "dongle_models",
    "vrpn_port",
    "mocap_rate_hz",
    "mocap_noise_m",
    "mocap_latency_s",
    "mocap_jitter_s",
    "vehicle",
    "bodies",
    "faults",
    "quiet",
    "test_params",
    "decks",
)
#: Deck names the config accepts → the firmware's ``deck`` parameter of that deck.
SIM_DECKS: Mapping[str, str] = MappingProxyType({"flow2": "bcFlow2", "ledring": "bcLedRing"})
_BODY_KEYS = ("name", "position", "yaw_deg", "replay")
_MODELS: dict[str, Literal["PA", "CR2"]] = {"PA": "PA", "CR2": "CR2"}


@dataclass(frozen=True, slots=True)
class FaultSpec:
    """What one fault kind needs: its target key (if any) and its parameter keys."""

    target: Literal["vehicle", "radio", "body"] | None
    target_required: bool
    params: tuple[str, ...]


#: The target and parameters of every kind in ``FAULT_KINDS`` (same order, same meaning).
FAULT_SPECS: Mapping[str, FaultSpec] = MappingProxyType(
    {
        "uplink_loss": FaultSpec("vehicle", True, ("percent",)),
        "ack_loss": FaultSpec("vehicle", True, ("percent",)),
        "burst_loss": FaultSpec("vehicle", True, ("duration_s",)),
        "latency": FaultSpec("vehicle", True, ("ms",)),
        "late_ack": FaultSpec("vehicle", True, ("percent",)),
        "unplug": FaultSpec("radio", True, ()),
        "same_address": FaultSpec("vehicle", True, ("other",)),
        "silent": FaultSpec("vehicle", True, ()),
        "reboot": FaultSpec("vehicle", True, ()),
        "weak_battery": FaultSpec("vehicle", True, ("voltage_v",)),
        "wind": FaultSpec("vehicle", False, ("force_n",)),
        "gust": FaultSpec("vehicle", False, ("force_n", "duration_s")),
        "motor_failure": FaultSpec("vehicle", True, ("motor",)),
        "mocap_dropout": FaultSpec("body", True, ("duration_s",)),
        "mocap_server_stop": FaultSpec(None, False, ("duration_s",)),
        "supervisor_locked": FaultSpec("vehicle", True, ()),
        "mocap_up_axis": FaultSpec(None, False, ("axis",)),
    }
)


def _read_dongle_models(
    table: Table, radios: Sequence[ReadRadio]
) -> MappingProxyType[int, Literal["PA", "CR2"]]:
    where = table.at("dongle_models")
    raw = table.optional("dongle_models")
    if raw is None:
        return MappingProxyType({})
    if not isinstance(raw, dict):
        raise where.error(f"expected a mapping of radio index to PA or CR2, got {describe(raw)}")
    indices = {radio.config.index for radio in radios}
    models: dict[int, Literal["PA", "CR2"]] = {}
    for key, value in raw.items():
        index = as_int(key, where)
        if index not in indices:
            raise where.key(str(index)).error(f"radio {index} is not declared under radios")
        model = as_str(value, where.key(str(index)))
        if model not in _MODELS:
            raise where.key(str(index)).error(f"{model!r} is not one of PA, CR2")
        models[index] = _MODELS[model]
    return MappingProxyType(models)


def _read_vehicle_overrides(table: Table) -> MappingProxyType[str, float]:
    where = table.at("vehicle")
    raw = as_mapping(table.optional("vehicle") or {}, where)
    return MappingProxyType({k: as_number(v, where.key(k)) for k, v in raw.items()})


def _read_bodies(table: Table) -> tuple[SimBodyConfig, ...]:
    bodies = []
    for where, entry in table.items("bodies", required=False):
        body = Table(entry, where, _BODY_KEYS)
        replay = None if body.optional("replay") is None else body.string("replay")
        bodies.append(
            SimBodyConfig(
                name=body.string("name"),
                # a replayed body starts where its recording does; position is then optional
                position=body.vec3("position", None if replay is None else (0.0, 0.0, 0.0)),
                yaw_deg=body.number("yaw_deg", 0.0),
                replay=replay,
            )
        )
    return tuple(bodies)


def read_sim(top: Table, radios: Sequence[ReadRadio]) -> tuple[SimConfig, Table]:
    """The ``sim`` section without its faults, and its table for ``read_faults``."""
    table = top.table("sim", _SIM_KEYS)
    defaults = SimConfig()
    config = SimConfig(
        seed=table.integer("seed", defaults.seed, 0, 2**32 - 1),
        dongle_model=_MODELS[table.choice("dongle_model", tuple(_MODELS), defaults.dongle_model)],
        dongle_models=_read_dongle_models(table, radios),
        vrpn_port=table.integer("vrpn_port", defaults.vrpn_port, 0, 65535),
        mocap_rate_hz=table.positive("mocap_rate_hz", defaults.mocap_rate_hz),
        mocap_noise_m=table.non_negative("mocap_noise_m", defaults.mocap_noise_m),
        mocap_latency_s=table.non_negative("mocap_latency_s", defaults.mocap_latency_s),
        mocap_jitter_s=table.non_negative("mocap_jitter_s", defaults.mocap_jitter_s),
        vehicle=_read_vehicle_overrides(table),
        bodies=_read_bodies(table),
        quiet=_flag(table, "quiet"),
        test_params=_flag(table, "test_params"),
    )
    return config, table


def _flag(table: Table, key: str) -> bool:
    value = table.optional(key)
    if value is None:
        return False
    if not isinstance(value, bool):
        raise table.at(key).error(f"expected true or false, got {describe(value)}")
    return value


def read_decks(
    sim: Table, vehicles: Sequence[VehicleConfig]
) -> MappingProxyType[str, tuple[str, ...]]:
    """``sim.decks``: vehicle name → the decks fitted to it (names of ``SIM_DECKS``)."""
    where = sim.at("decks")
    raw = as_mapping(sim.optional("decks") or {}, where)
    names = [vehicle.name for vehicle in vehicles]
    decks: dict[str, tuple[str, ...]] = {}
    for name, entry in raw.items():
        at = where.key(str(name))
        if name not in names:
            raise at.error(f"unknown vehicle {name!r}{_suggest(str(name), names)}")
        fitted = []
        for k, deck in enumerate(entry if isinstance(entry, list) else [entry]):
            deck_name = as_str(deck, at.item(k) if isinstance(entry, list) else at)
            if deck_name not in SIM_DECKS:
                known = ", ".join(SIM_DECKS)
                hint = _suggest(deck_name, SIM_DECKS) or f"; known decks: {known}"
                raise at.error(f"unknown deck {deck_name!r}{hint}")
            fitted.append(deck_name)
        decks[name] = tuple(fitted)
    return MappingProxyType(decks)


def _in_range(value: float, low: float, high: float, unit: str, where: Where) -> float:
    if not low <= value <= high:
        raise where.error(f"{value:g}{unit} is out of range {low:g}-{high:g}")
    return value


def _read_param(
    table: Table, name: str, vehicle: str | None, vehicles: Collection[str]
) -> float | tuple[float, ...] | str:
    where = table.at(name)
    if name == "percent":
        return _in_range(table.number(name), 0.0, 100.0, " %", where)
    if name in ("duration_s", "ms"):
        return table.positive(name)
    if name == "voltage_v":
        # 2.0 V is where the firmware's battery compensation stops the motors (sim.md §1.6).
        return _in_range(table.number(name), 2.0, 4.2, " V", where)
    if name == "motor":
        return table.integer(name, None, 1, 4)
    if name == "force_n":
        return table.vec3(name)
    if name == "axis":
        axis = table.string(name)
        if axis not in ("x", "y", "z"):
            raise where.error(f"{axis!r} is not one of x, y, z{_suggest(axis, ('x', 'y', 'z'))}")
        return axis
    other = table.string(name)
    if other not in vehicles:
        raise where.error(f"unknown vehicle {other!r}{_suggest(other, vehicles)}")
    if other == vehicle:
        raise where.error(f"{other!r} is the faulty vehicle itself; name a second vehicle")
    return other


def _read_target(
    table: Table,
    spec: FaultSpec,
    vehicles: Collection[str],
    radios: Collection[int],
    bodies: Collection[str],
) -> tuple[str | None, int | None, str | None]:
    if spec.target is None or (not spec.target_required and spec.target not in table):
        return None, None, None
    where = table.at(spec.target)
    if spec.target == "radio":
        index = table.integer("radio", None, 0, 255)
        if index not in radios:
            raise where.error(f"radio {index} is not declared under radios")
        return None, index, None
    name = table.string(spec.target)
    known = vehicles if spec.target == "vehicle" else bodies
    if name not in known:
        raise where.error(f"unknown {spec.target} {name!r}{_suggest(name, known)}")
    return (name, None, None) if spec.target == "vehicle" else (None, None, name)


def read_faults(
    sim: Table,
    vehicles: Sequence[VehicleConfig],
    radios: Sequence[ReadRadio],
    bodies: Collection[str],
) -> tuple[FaultConfig, ...]:
    """The ``sim.faults`` list; each kind allows exactly its target and parameter keys."""
    names = [vehicle.name for vehicle in vehicles]
    indices = [radio.config.index for radio in radios if radio.explicit_index]
    faults = []
    for where, entry in sim.items("faults", required=False):
        raw = as_mapping(entry, where)
        if raw.get("kind") is None:
            raise where.key("kind").error("missing required key")
        kind = as_str(raw["kind"], where.key("kind"))
        if kind not in FAULT_KINDS:
            hint = _suggest(kind, FAULT_KINDS) or f"; known kinds: {', '.join(FAULT_KINDS)}"
            raise where.key("kind").error(f"unknown fault kind {kind!r}{hint}")
        spec = FAULT_SPECS[kind]
        target = () if spec.target is None else (spec.target,)
        table = Table(raw, where, ("kind", *target, "at_s", *spec.params))
        vehicle, radio, body = _read_target(table, spec, names, indices, bodies)
        params = {name: _read_param(table, name, vehicle, names) for name in spec.params}
        faults.append(
            FaultConfig(
                kind=kind,
                at_s=table.non_negative("at_s", 0.0),
                vehicle=vehicle,
                radio=radio,
                body=body,
                params=MappingProxyType(params),
            )
        )
    return tuple(faults)
