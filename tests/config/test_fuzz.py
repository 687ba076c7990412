"""Whatever the file holds, the loader either returns a config or raises one-line ConfigError."""

from __future__ import annotations

import math
import re

from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.config import StationConfig
from swarmctl.errors import ConfigError
from tests.config.build import build, edit, load_data

PATHS = [
    "radios",
    "radios[0]",
    "radios[0].index",
    "radios[1].ard_us",
    "mocap",
    "mocap.server",
    "mocap.axes",
    "control",
    "control.profiles",
    "vehicles",
    "vehicles[0]",
    "vehicles[0].uri",
    "vehicles[1].start",
    "vehicles[2].gains",
    "flight",
    "flight.geofence",
    "flight.gesture",
    "sim",
    "sim.bodies",
    "sim.faults",
    "sim.dongle_models",
]

scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(2**40), 2**40)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(["cf1", "hand", "radio://0/80/2M/E7", "tcp://h:1", "seed", "x", "-z"])
)
values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.sampled_from(["kind", "name", "base", "z", "kp", "min", "max"]), inner)
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(path=st.sampled_from(PATHS), value=values)
def test_any_value_anywhere_gives_a_config_or_one_line_error(path: str, value: object) -> None:
    data = build()
    edit(data, path, value)
    try:
        config = load_data(data)
    except ConfigError as exc:
        message = str(exc)
        assert re.match(r"t\.yaml(:\d+)?: ", message), message
        assert "\n" not in message
    else:
        assert isinstance(config, StationConfig)
        assert all(math.isfinite(c) for v in config.vehicles for c in v.start)
