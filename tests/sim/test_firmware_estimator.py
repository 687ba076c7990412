"""The estimate as a cflib client sees it: Kalman variances with extpos, baro altitude without.

cflib's ``reset_estimator`` writes ``kalman.resetEstimation`` and then waits until
``kalman.varPX/PY/PZ`` each spread by less than 0.001 over ten samples; without a position
measurement the firmware's variances keep growing, so that never happens.
"""

from __future__ import annotations

import numpy as np

from swarmctl import protocol as p
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm
from tests.sim._firmware_host import PIPE, HostLink, packet

VARIANCES = ("varPX", "varPY", "varPZ")


def _vehicle(params: VehicleParams) -> tuple[SimSwarm, SimCrazyflie, HostLink]:
    swarm = SimSwarm(params, np.array([[0.3, -0.2, 0.0]]))
    vehicle = SimCrazyflie(swarm, 0, PIPE, build=FirmwareBuild())
    return swarm, vehicle, HostLink(vehicle, step=0.005)


def _run(link: HostLink, seconds: float, *, extpos: bool) -> list[dict[str, float]]:
    """Advance ``seconds`` with 200 packets/s (extpos at 100 Hz if asked); sample at 10 Hz."""
    samples = []
    position = p.ExternalPosition(0.3, -0.2, 0.0).encode()
    for step in range(round(seconds / link.step)):
        if extpos and step % 2 == 0:
            link.send(packet(p.Port.LOCALIZATION, 0, position))
        else:
            link.poll(1)
        if step % 20 == 19:
            names = [f"kalman.{n}" for n in (*VARIANCES, "varX", "varZ")]
            samples.append({name: link.vehicle._read(name) for name in names})
    return samples


def _converged(samples: list[dict[str, float]]) -> bool:
    """cflib's test: the last ten samples of each velocity variance within 0.001."""
    last = samples[-10:]
    return all(
        max(s[f"kalman.{n}"] for s in last) - min(s[f"kalman.{n}"] for s in last) < 0.001
        for n in VARIANCES
    )


def _reset(link: HostLink) -> None:
    ident = link.vehicle.params.ident("kalman.resetEstimation")
    assert ident is not None
    link.send(packet(p.Port.PARAM, 2, ident.to_bytes(2, "little") + b"\x01"))


def test_variances_fall_with_extpos_grow_without_and_reset_restores_them() -> None:
    _, _, link = _vehicle(VehicleParams())
    link.request(packet(p.Port.PARAM, 0, b"\x03"), port=p.Port.PARAM, channel=0)  # V2 ids
    _reset(link)
    start = _run(link, 0.2, extpos=False)[-1]
    assert start["kalman.varX"] > 50.0
    assert start["kalman.varZ"] > 0.5
    tracked = _run(link, 2.5, extpos=True)
    assert tracked[-1]["kalman.varX"] < 1e-3
    assert _converged(tracked)
    lost = _run(link, 6.0, extpos=False)
    assert lost[-1]["kalman.varPX"] > 10 * tracked[-1]["kalman.varPX"]
    assert lost[-1]["kalman.varX"] > 10 * tracked[-1]["kalman.varX"]
    assert not _converged(lost)
    _reset(link)
    again = _run(link, 0.2, extpos=False)[-1]
    assert again["kalman.varX"] > 50.0


def test_without_extpos_z_comes_from_the_barometer_noisy_and_not_true() -> None:
    swarm, vehicle, link = _vehicle(VehicleParams())
    zs = []
    for _ in range(40):
        link.poll(10)
        zs.append(vehicle._read("stateEstimate.z"))
    assert all(z != 0.0 for z in zs)
    assert abs(float(np.mean(zs))) < 0.2
    assert float(np.std(zs)) > 0.001
    swarm.set_pose(0, (0.3, -0.2, 1.0))  # lifted by hand to 1 m (the floor no longer holds it)
    swarm.spawn_hovering(0)
    lifted = []
    for _ in range(20):
        link.poll(4)
        swarm.set_pose(0, (0.3, -0.2, 1.0))
        lifted.append(vehicle._read("stateEstimate.z"))
    assert abs(lifted[-1] - 1.0) < 0.3
    assert lifted[-1] != float(swarm.position[0, 2])
    assert vehicle._read("baro.asl") != 1.0
    assert vehicle._read("stateEstimate.x") == 0.0  # no horizontal position without a system


def test_quiet_altitude_is_exact() -> None:
    _, vehicle, link = _vehicle(VehicleParams().quiet())
    link.poll(40)
    assert vehicle._read("stateEstimate.z") == 0.0
