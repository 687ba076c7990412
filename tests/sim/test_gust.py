"""The ``gust`` fault: a force on top of the constant wind for ``duration_s``, then off again."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl.config import loads
from swarmctl.sim import state as st
from swarmctl.sim.fleet import SimFleet

CONFIG = """
radios: [{index: 0}]
mocap: {server: "tcp://127.0.0.1:3883"}
vehicles:
  - {name: a, uri: "radio://0/80/2M/E7E7E7E701", start: [0.0, 0.0, 0.0]}
  - {name: b, uri: "radio://0/80/2M/E7E7E7E702", start: [1.0, 0.0, 0.0]}
sim:
  faults:
    - {kind: wind, force_n: [0.002, 0.0, 0.0], at_s: 0.1}
    - {kind: gust, vehicle: a, force_n: [0.0, 0.01, 0.0], at_s: 0.3, duration_s: 0.5}
    - {kind: gust, force_n: [0.0, 0.0, -0.004], at_s: 0.6, duration_s: 0.4}
"""


def _wind(fleet: SimFleet) -> list[list[float]]:
    state = fleet.swarm._s  # the wind rows are not part of the public read-outs
    rows: list[list[float]] = np.stack(
        [state[st.WIND_X], state[st.WIND_Y], state[st.WIND_Z]], axis=1
    ).tolist()
    return rows


def test_gusts_add_to_the_wind_for_their_duration_only() -> None:
    fleet = SimFleet.from_config(loads(CONFIG), compiled=False)
    fleet.advance(0.2)
    assert _wind(fleet) == [[0.002, 0.0, 0.0], [0.002, 0.0, 0.0]]
    fleet.advance(0.4)
    assert _wind(fleet) == [[0.002, 0.01, 0.0], [0.002, 0.0, 0.0]]
    fleet.advance(0.7)  # the second gust blows on both, on top of the first
    assert _wind(fleet)[0] == pytest.approx([0.002, 0.01, -0.004])
    assert _wind(fleet)[1] == pytest.approx([0.002, 0.0, -0.004])
    fleet.advance(0.9)  # the first gust is over
    assert _wind(fleet)[0] == pytest.approx([0.002, 0.0, -0.004])
    fleet.advance(1.1)  # both over: the wind as before
    assert np.allclose(_wind(fleet), [[0.002, 0.0, 0.0], [0.002, 0.0, 0.0]], atol=1e-12)
    assert [f.kind for f in fleet.applied] == ["wind", "gust", "gust"]


def test_a_gust_needs_its_duration() -> None:
    from swarmctl.errors import ConfigError

    broken = CONFIG.replace(", duration_s: 0.4", "")
    with pytest.raises(ConfigError, match=r"sim\.faults\[2\]\.duration_s"):
        loads(broken)
