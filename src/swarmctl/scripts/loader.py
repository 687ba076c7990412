"""Parse scripted-flight YAML into a :class:`Script`, and bind it to a configuration.

``load_script(path)`` checks the file's shape (docs/scripts.md); ``bind_script(script, config)``
checks the names it uses against the configuration (vehicles, bodies, radios) and returns the
configuration the flight runs with: the script's seed and its fixed-time faults merged into
``sim.faults`` (specs in config/_sim.py ``FAULT_SPECS``). Every problem is one ``ScriptError``
line naming the file and the step (``flights/x.yaml: steps[3]: unknown vehicle 'cf9'``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import yaml

from swarmctl import commands as cmd
from swarmctl.config._node import line_of
from swarmctl.config.files import read_small_text
from swarmctl.config.loader import key_lines
from swarmctl.config.schema import FaultConfig
from swarmctl.errors import ConfigError, ScriptError
from swarmctl.flight.states import FlightState
from swarmctl.flight.trajectory import parse_trajectory_csv
from swarmctl.scripts._keys import one_of, unknown
from swarmctl.scripts.randomize import check_targets, parse_randomize
from swarmctl.scripts.schema import (
    EXPECTATION_KINDS,
    CommandStep,
    Expectation,
    FaultStep,
    HandWaypoint,
    MocapFaultStep,
    Script,
    Step,
)

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.config.schema import StationConfig
    from swarmctl.model import Vec3

__all__ = ["bind_script", "load_script", "loads_script"]

_TOP_KEYS = ("description", "config", "duration_s", "seed", "steps", "expect", "randomize")
_ACTIONS = (
    "takeoff",
    "land",
    "goto",
    "estop",
    "key",
    "follow",
    "hand",
    "mocap_dropout",
    "server_stop",
    "radio_loss",
    "unplug",
    "wind",
    "trajectory",
)
_STEP_OPTIONS = {
    "goto": ("vehicle", "yaw_deg"),
    "trajectory": ("vehicle", "relative", "reverse", "time_scale"),
    "mocap_dropout": ("duration_s",),
    "radio_loss": ("percent",),
    "wind": ("vehicle", "duration_s"),
}
_WAYPOINT_KEYS = ("after", "position", "tilt_toward_deg", "tilt_side_deg")
_EXPECT_OPTIONS = ("vehicle", "vehicles", "after", "from", "until", "band_m")
_STATE_NAMES = tuple(state.name for state in FlightState)
#: The key names ``key:`` accepts (commands.parse_key), as the user guide spells them.
_KEY_NAMES = "t, l, space, f, a, q, 1-9, up, down, left, right, pageup, pagedown"


class _Where:
    """A place in the script for error messages: ``path:9: steps[2].goto`` (its line when the
    text had lines, as configuration errors give theirs)."""

    def __init__(self, path: str, where: str = "", lines: Mapping[str, int] | None = None) -> None:
        self.path, self.where, self.lines = path, where, lines or {}

    def at(self, part: str) -> _Where:
        sep = "" if not self.where or part.startswith("[") else "."
        return _Where(self.path, f"{self.where}{sep}{part}", self.lines)

    def error(self, message: str) -> ScriptError:
        if not self.where:
            return ScriptError(f"{self.path}: {message}")
        line = line_of(self.lines, self.where)
        source = self.path if line is None else f"{self.path}:{line}"
        return ScriptError(f"{source}: {self.where}: {message}")


def _mapping(raw: object, where: _Where, allowed: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(raw, dict):
        raise where.error(f"expected a mapping, got {type(raw).__name__}")
    for key in raw:
        if key not in allowed:
            raise where.error(unknown(key, allowed))
    return raw


def _number(raw: object, where: _Where, *, positive: bool = False) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float) or not math.isfinite(raw):
        raise where.error(f"expected a number, got {raw!r}")
    if positive and raw <= 0:
        raise where.error(f"expected a positive number, got {raw!r}")
    if raw < 0:
        raise where.error(f"expected a number >= 0, got {raw!r}")
    return float(raw)


def _vec3(raw: object, where: _Where) -> Vec3:
    if not isinstance(raw, list) or len(raw) != 3:
        raise where.error(f"expected [x, y, z], got {raw!r}")
    values = []
    for i, item in enumerate(raw):
        if isinstance(item, bool) or not isinstance(item, int | float):
            raise where.at(f"[{i}]").error(f"expected a number, got {item!r}")
        values.append(float(item))
    return (values[0], values[1], values[2])


def _name(raw: object, where: _Where) -> str | None:
    """A vehicle name, or None for ``all``/``true``."""
    if raw is True or raw == "all" or raw is None:
        return None
    if not isinstance(raw, str):
        raise where.error(f"expected a vehicle name or 'all', got {raw!r}")
    return raw


def _parse_step(raw: object, index: int, where: _Where) -> tuple[Step | None, list[HandWaypoint]]:
    if not isinstance(raw, dict):
        raise where.error(f"expected a mapping with 'at' and an action, got {raw!r}")
    options = tuple(dict.fromkeys(o for opts in _STEP_OPTIONS.values() for o in opts))
    try:
        action = one_of(raw, _ACTIONS, ("at", *options))
    except ValueError as exc:
        raise where.error(str(exc)) from None
    table = _mapping(raw, where, ("at", action, *_STEP_OPTIONS.get(action, ())))
    if "at" not in table:
        raise where.error("missing 'at' (seconds)")
    at = _number(table["at"], where.at("at"))
    value, here = table[action], where.at(action)
    if action == "hand":
        return None, _parse_hand(value, at, here)
    if action in ("mocap_dropout", "server_stop"):
        if action == "server_stop":
            return MocapFaultStep(at, _number(value, here, positive=True), None, index), []
        if "duration_s" not in table:
            raise where.error("mocap_dropout needs duration_s")
        body = _name(value, here)
        if body is None:
            raise here.error("name the body that disappears")
        duration = _number(table["duration_s"], where.at("duration_s"), positive=True)
        return MocapFaultStep(at, duration, body, index), []
    if action in ("radio_loss", "unplug", "wind"):
        return FaultStep(at, _fault(action, value, table, where), index), []
    follow = None if action != "follow" else value in (True, "on")
    return CommandStep(at, _command(action, value, table, where), index, follow), []


def _command(action: str, value: object, table: Mapping[str, Any], where: _Where) -> cmd.Command:
    here = where.at(action)
    if action == "takeoff":
        return cmd.Takeoff(_name(value, here))
    if action == "land":
        return cmd.Land(_name(value, here))
    if action == "estop":
        return cmd.EmergencyStop(_name(value, here))
    if action == "goto":
        x, y, z = _vec3(value, here)
        yaw = table.get("yaw_deg")
        yaw_deg = None if yaw is None else _signed(yaw, where.at("yaw_deg"))
        return cmd.GoTo(x, y, z, _name(table.get("vehicle"), where.at("vehicle")), yaw_deg)
    if action == "trajectory":
        return _trajectory(value, table, where)
    if action == "follow":
        if value not in (True, False, "on", "off"):
            raise here.error(f"expected on or off, got {value!r}")
        return cmd.ToggleFollow()
    key = str(value)
    command = cmd.parse_key(key)
    if command is None:
        raise here.error(f"{key!r} is not a key of the station; keys: {_KEY_NAMES}")
    return command


def _trajectory(value: object, table: Mapping[str, Any], where: _Where) -> cmd.StartTrajectory:
    """``trajectory: FILE.csv`` (relative to the script), checked now: a bad file is an error
    at load time, not in flight."""
    here = where.at("trajectory")
    if not isinstance(value, str) or not value:
        raise here.error(f"expected a trajectory CSV file, got {value!r}")
    path = Path(where.path).parent / value
    text = read_small_text(path, "trajectory file", ScriptError)
    try:
        parse_trajectory_csv(text, str(path))
    except ConfigError as exc:
        raise here.error(str(exc)) from None
    flags = {}
    for key, default in (("relative", True), ("reverse", False)):
        flag = table.get(key, default)
        if not isinstance(flag, bool):
            raise where.at(key).error(f"expected true or false, got {flag!r}")
        flags[key] = flag
    scale = _number(table.get("time_scale", 1.0), where.at("time_scale"), positive=True)
    vehicle = _name(table.get("vehicle"), where.at("vehicle"))
    return cmd.StartTrajectory(text, str(path), vehicle, flags["relative"], flags["reverse"], scale)


def _fault(action: str, value: object, table: Mapping[str, Any], where: _Where) -> FaultConfig:
    here = where.at(action)
    if action == "radio_loss":
        vehicle = _name(value, here)
        if vehicle is None or "percent" not in table:
            raise where.error("radio_loss needs a vehicle name and percent")
        percent = _number(table["percent"], where.at("percent"))
        if percent > 100:
            raise where.at("percent").error(f"{percent:g} % is more than 100 %")
        params: dict[str, float | tuple[float, ...] | str] = {"percent": percent}
        return FaultConfig("uplink_loss", vehicle=vehicle, params=MappingProxyType(params))
    if action == "unplug":
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise here.error(f"expected a radio index, got {value!r}")
        return FaultConfig("unplug", radio=value)
    vehicle = _name(table.get("vehicle"), where.at("vehicle"))
    params = {"force_n": _vec3(value, here)}
    if "duration_s" in table:  # a gust: the force for that long, then the wind as before
        params["duration_s"] = _number(table["duration_s"], where.at("duration_s"), positive=True)
    kind = "gust" if "duration_s" in table else "wind"
    return FaultConfig(kind, vehicle=vehicle, params=MappingProxyType(params))


def _parse_hand(raw: object, at: float, where: _Where) -> list[HandWaypoint]:
    if not isinstance(raw, list) or not raw:
        raise where.error("expected a list of waypoints {after, position, tilt_toward_deg}")
    points = []
    for i, entry in enumerate(raw):
        here = where.at(f"[{i}]")
        table = _mapping(entry, here, _WAYPOINT_KEYS)
        if "position" not in table:
            raise here.error("missing 'position'")
        points.append(
            HandWaypoint(
                at + _number(table.get("after", 0.0), here.at("after")),
                _vec3(table["position"], here.at("position")),
                _signed(table.get("tilt_toward_deg", 0.0), here.at("tilt_toward_deg")),
                _signed(table.get("tilt_side_deg", 0.0), here.at("tilt_side_deg")),
            )
        )
    return points


def _signed(raw: object, where: _Where) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float) or not math.isfinite(raw):
        raise where.error(f"expected a number, got {raw!r}")
    return float(raw)


def _parse_expectation(raw: object, index: int, where: _Where) -> Expectation:
    if not isinstance(raw, dict):
        raise where.error(f"expected a mapping, got {raw!r}")
    try:
        kind = one_of(raw, tuple(EXPECTATION_KINDS), _EXPECT_OPTIONS)
    except ValueError as exc:
        raise where.error(str(exc)) from None
    table = _mapping(raw, where, (kind, *_EXPECT_OPTIONS))
    value = table[kind]
    here = where.at(kind)
    if kind in ("final_state", "state_change"):
        if not isinstance(value, str):
            raise here.error(f"expected a state name, got {value!r}")
        value = value.upper()
        if value not in _STATE_NAMES:
            raise here.error(unknown(value, _STATE_NAMES, "state"))
    elif kind.endswith("_below") or kind == "no_stale_data":
        value = _number(value, here, positive=True)
    elif value is not True:
        raise here.error(f"expected true, got {value!r}")
    vehicles: tuple[str, ...] = ()
    if "vehicle" in table:
        vehicles = (str(table["vehicle"]),)
    elif "vehicles" in table:
        if not isinstance(table["vehicles"], list):
            raise where.at("vehicles").error("expected a list of vehicle names")
        vehicles = tuple(str(v) for v in table["vehicles"])
    window = None
    if "from" in table or "until" in table:
        start = _number(table.get("from", 0.0), where.at("from"))
        end = _number(table.get("until", 1e9), where.at("until"))
        if end < start:
            raise where.error(f"until {end:g} is before from {start:g}")
        window = (start, end)
    return Expectation(
        kind=kind,
        value=value,
        vehicles=vehicles,
        after=_number(table.get("after", 0.0), where.at("after")),
        window=window,
        band_m=_number(table.get("band_m", 0.05), where.at("band_m"), positive=True),
        index=index,
    )


def loads_script(text: str, path: str = "<script>") -> Script:
    """Parse a script from YAML text; ``path`` is used in messages and to resolve ``config``.

    Raises:
        ScriptError: for YAML that does not parse or a script that is not valid.
    """
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            raw = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        raise _Where(path).error(f"not valid YAML: {str(exc).splitlines()[0]}") from exc
    lines = MappingProxyType({} if node is None else key_lines(node))
    top = _Where(path, lines=lines)
    table = _mapping(raw, top, _TOP_KEYS)
    if "duration_s" not in table:
        raise top.error("missing 'duration_s'")
    duration = _number(table["duration_s"], top.at("duration_s"), positive=True)
    seed = table.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise top.at("seed").error(f"expected an integer >= 0, got {seed!r}")
    config = table.get("config")
    if config is not None:
        if not isinstance(config, str):
            raise top.at("config").error(f"expected a path, got {config!r}")
        config = str(Path(path).parent / config)
    steps: list[Step] = []
    hand: list[HandWaypoint] = []
    raw_steps = table.get("steps") or []
    if not isinstance(raw_steps, list):
        raise top.at("steps").error("expected a list of steps")
    for i, entry in enumerate(raw_steps):
        step, points = _parse_step(entry, i, top.at(f"steps[{i}]"))
        if step is not None:
            if step.at > duration:
                raise top.at(f"steps[{i}]").error(f"at {step.at:g} s is after duration_s")
            steps.append(step)
        hand.extend(points)
    raw_expect = table.get("expect") or []
    if not isinstance(raw_expect, list):
        raise top.at("expect").error("expected a list of expectations")
    expectations = tuple(
        _parse_expectation(entry, i, top.at(f"expect[{i}]")) for i, entry in enumerate(raw_expect)
    )
    return Script(
        path=path,
        config=config,
        duration_s=duration,
        seed=seed,
        steps=tuple(sorted(steps, key=lambda s: s.at)),
        hand=tuple(sorted(hand, key=lambda p: p.at)),
        expectations=expectations,
        randomize=parse_randomize(table.get("randomize"), top.at("randomize")),
        lines=lines,
    )


def load_script(path: str | Path) -> Script:
    """Read and parse a script file.

    Raises:
        ScriptError: when the file cannot be read or is not a valid script.
    """
    text = read_small_text(path, "flight script", ScriptError)
    return loads_script(text, str(path))


def _check_vehicle(name: str | None, config: StationConfig, where: _Where) -> None:
    names = [v.name for v in config.vehicles]
    if name is not None and name not in names:
        raise where.error(f"unknown vehicle {name!r}; the configuration has {', '.join(names)}")


def bind_script(script: Script, config: StationConfig, origin: float = 0.0) -> StationConfig:
    """Check the script's names against ``config``; return the configuration to fly.

    The returned configuration has the script's seed (when it gives one) and its fixed-time
    faults appended to ``sim.faults``, with ``at_s`` = ``origin`` + the step's ``at``
    (``origin``: the simulator's time at script time 0, the event loop's time).

    Raises:
        ScriptError: for a vehicle, body or radio the configuration does not have.
    """
    top = _Where(script.path, lines=script.lines)
    bodies = {v.body for v in config.vehicles} | {b.name for b in config.sim.bodies}
    radios = {r.index for r in config.radios}
    faults = list(config.sim.faults)
    for step in script.steps:
        where = top.at(f"steps[{step.index}]")
        if isinstance(step, CommandStep):
            _check_vehicle(getattr(step.command, "vehicle", None), config, where)
        elif isinstance(step, MocapFaultStep):
            if step.body is not None and step.body not in bodies:
                raise where.error(f"unknown body {step.body!r}; known: {', '.join(sorted(bodies))}")
        else:
            _check_vehicle(step.fault.vehicle, config, where)
            if step.fault.radio is not None and step.fault.radio not in radios:
                raise where.error(f"radio {step.fault.radio} is not declared under radios")
            faults.append(dataclasses.replace(step.fault, at_s=origin + step.at))
    for expectation in script.expectations:
        for name in expectation.vehicles:
            _check_vehicle(name, config, top.at(f"expect[{expectation.index}]"))
    check_targets(
        script.randomize,
        vehicles=[v.name for v in config.vehicles],
        bodies=sorted(bodies),
        radios=sorted(radios),
        where=top.at("randomize"),
    )
    if script.hand and config.flight.gesture is None:
        raise top.error("the script moves the hand but the configuration has no flight.gesture")
    sim = dataclasses.replace(
        config.sim,
        faults=tuple(faults),
        seed=config.sim.seed if script.seed is None else script.seed,
    )
    return dataclasses.replace(config, sim=sim)
