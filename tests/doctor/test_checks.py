"""The doctor's go / no-go rules, from plain measurements (no USB, no sockets, no clock)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from swarmctl.config import loads
from swarmctl.doctor import Check, Measurements, Section, Status, run_checks, verdict
from swarmctl.doctor.checks import radio_plan_checks, stray_addresses, usb_checks
from swarmctl.doctor.measurements import (
    BodySample,
    DongleSeen,
    MocapMeasurement,
    UsbMeasurement,
    VehicleMeasurement,
)
from swarmctl.doctor.mocap_checks import mocap_checks, streamed_up_axis, tilt_deg
from swarmctl.doctor.report import report_lines, report_object
from swarmctl.doctor.vehicle_checks import min_battery_v, vehicle_checks
from swarmctl.model import DEFAULT_ADDRESS, DataRate, RadioUri
from swarmctl.protocol import SupervisorFlag
from swarmctl.radio.budget import estimate_budget
from swarmctl.radio.crazyradio import UDEV_RULE

FOUR = loads((Path(__file__).resolve().parents[2] / "configs" / "four.yaml").read_text())
LEVEL = (0.0, 0.0, 0.0, 1.0)
READY = int(SupervisorFlag.CAN_BE_ARMED | SupervisorFlag.CAN_FLY)


def _usb(**changes: object) -> UsbMeasurement:
    dongles = (
        DongleSeen(0, "CAFE000000", "PA", "99.55"),
        DongleSeen(1, "CAFE000001", "PA", "99.55"),
    )
    return dataclasses.replace(UsbMeasurement("libusb-1.0", None, dongles), **changes)


def _body(name: str, position: tuple[float, float, float], **changes: object) -> BodySample:
    return dataclasses.replace(BodySample(name, 100, 100.0, 4.0, position, LEVEL), **changes)


def _bodies(config=FOUR, **moved: tuple[float, float, float]) -> tuple[BodySample, ...]:
    bodies = [_body(v.body, moved.get(v.body, v.start)) for v in config.vehicles]
    return (*bodies, _body("hand", (0.0, -1.5, 1.0)))


def _mocap(bodies: tuple[BodySample, ...] | None = None) -> MocapMeasurement:
    return MocapMeasurement(
        "tcp://127.0.0.1:3883", None, 1.0, _bodies() if bodies is None else bodies
    )


def _vehicle(name: str, **changes: object) -> VehicleMeasurement:
    uri = next(v.uri for v in FOUR.vehicles if v.name == name)
    healthy = VehicleMeasurement(
        name, uri, answered=True, pings=20, echoes=20, transactions=40, acks=40, latency_ms=2.0,
        protocol_version=12, vbat_v=4.1, supervisor_info=READY, toc_warm=True,
    )  # fmt: skip
    return dataclasses.replace(healthy, **changes)


def _healthy() -> Measurements:
    return Measurements(
        usb=_usb(),
        mocap=_mocap(),
        vehicles=tuple(_vehicle(v.name) for v in FOUR.vehicles),
        models={0: "PA", 1: "PA"},
    )


def _checks(measured: Measurements, config=FOUR) -> list[Check]:
    budgets = estimate_budget(config, models=measured.models)
    return run_checks(config, measured, budgets, rule=UDEV_RULE)


def _failures(checks: list[Check]) -> list[Check]:
    return [c for c in checks if c.status is Status.FAIL]


def test_the_healthy_lab_is_go_with_every_section_in_order() -> None:
    checks = _checks(_healthy())
    assert verdict(checks)
    assert all(c.status is Status.OK for c in checks)
    sections = [c.section for c in checks]
    assert sections == sorted(sections, key=list(Section).index)
    assert set(sections) == set(Section)


def test_one_failure_makes_no_go_and_a_warning_does_not() -> None:
    warned = [Check.ok(Section.USB, "a"), Check.warn(Section.MOCAP, "b")]
    assert verdict(warned)
    assert not verdict([*warned, Check.fail(Section.RADIO, "c", "do d")])


def test_no_libusb_is_one_failure_naming_the_package() -> None:
    (check,) = usb_checks(FOUR, _usb(backend_error="no libusb backend could be loaded"), UDEV_RULE)
    assert check.status is Status.FAIL
    assert check.fix is not None
    assert "libusb-1.0" in check.fix


def test_a_missing_dongle_fails_by_index_and_by_serial() -> None:
    checks = usb_checks(FOUR, _usb(dongles=_usb().dongles[:1]), UDEV_RULE)
    assert [c.status for c in checks] == [Status.OK, Status.OK, Status.FAIL]
    assert "radio 1 is not plugged in" in checks[2].detail
    by_serial = dataclasses.replace(
        FOUR, radios=(dataclasses.replace(FOUR.radios[0], serial="BEEF000000"), FOUR.radios[1])
    )
    checks = usb_checks(by_serial, _usb(), UDEV_RULE)
    assert [c.status for c in checks] == [Status.OK, Status.FAIL, Status.OK]
    assert "serial BEEF000000" in checks[1].detail


def test_a_permission_problem_on_linux_gives_the_exact_udev_line() -> None:
    unreadable = (DongleSeen(0, None, "PA", "99.55"), _usb().dongles[1])
    checks = usb_checks(FOUR, _usb(dongles=unreadable), UDEV_RULE)
    (failed,) = _failures(checks)
    assert "permission denied" in failed.detail
    assert failed.fix is not None
    assert f"echo '{UDEV_RULE}' | sudo tee /etc/udev/rules.d/99-crazyradio.rules" in failed.fix
    elsewhere = usb_checks(FOUR, _usb(dongles=unreadable, linux=False), UDEV_RULE)
    assert "udev" not in (_failures(elsewhere)[0].fix or "")


def test_an_unreachable_mocap_server_is_one_failure() -> None:
    (check,) = mocap_checks(FOUR, MocapMeasurement("tcp://10.0.0.9:3883", "connection refused"))
    assert check.status is Status.FAIL
    assert "unreachable: connection refused" in check.detail


def test_a_missing_body_fails_and_lists_what_the_server_sends() -> None:
    bodies = (*tuple(b for b in _bodies() if b.name != "hand"), _body("Hand", (0, -1.5, 1)))
    checks = mocap_checks(FOUR, _mocap(bodies))
    (failed,) = _failures(checks)
    assert failed.detail == "body hand (gesture) is not streamed (the server sends: Hand)"
    assert any(c.status is Status.WARN and "Hand" in c.detail for c in checks)


def test_a_gesture_body_is_wanted_only_when_gesture_is_set() -> None:
    no_gesture = dataclasses.replace(FOUR, flight=dataclasses.replace(FOUR.flight, gesture=None))
    bodies = tuple(b for b in _bodies() if b.name != "hand")
    assert not _failures(mocap_checks(no_gesture, _mocap(bodies)))
    assert _failures(mocap_checks(FOUR, _mocap(bodies)))


@pytest.mark.parametrize(
    ("changes", "status", "words"),
    [
        ({"age_ms": 500.0}, Status.FAIL, "stale"),
        ({"age_ms": None, "frames": 0}, Status.FAIL, "not streamed"),
        ({"rate_hz": 40.0}, Status.FAIL, "too slow"),
        ({"rate_hz": 70.0}, Status.WARN, "not the configured rate"),
        ({"rate_hz": 95.0}, Status.OK, "95 Hz (mocap.rate_hz 100)"),
    ],
)
def test_a_body_s_rate_and_age_against_the_config(
    changes: dict[str, object], status: Status, words: str
) -> None:
    bodies = tuple(dataclasses.replace(b, **changes) if b.name == "cf2" else b for b in _bodies())
    (check,) = [c for c in mocap_checks(FOUR, _mocap(bodies)) if c.detail.startswith("body cf2")]
    assert check.status is status
    assert words in check.detail


def test_tilt_of_level_sideways_and_flipped_bodies() -> None:
    half = math.sqrt(0.5)
    assert tilt_deg(LEVEL) == pytest.approx(0.0)
    assert tilt_deg((0.0, 0.0, half, half)) == pytest.approx(0.0)  # a yaw is no tilt
    assert tilt_deg((half, 0.0, 0.0, half)) == pytest.approx(90.0)
    assert tilt_deg((1.0, 0.0, 0.0, 0.0)) == pytest.approx(180.0)


def _frame(checks: list[Check], name: str) -> Check:
    (check,) = [c for c in checks if c.detail.startswith(f"frame {name}")]
    return check


def test_a_y_up_stream_read_as_z_up_is_named_with_its_fix() -> None:
    # Motive y-up: mocap (x, y, z) = world (x, z, -y), read here as if it were world.
    moved = {v.body: (v.start[0], v.start[2], -v.start[1]) for v in FOUR.vehicles}
    bodies = _bodies(**moved)
    assert streamed_up_axis(FOUR, bodies) == "y"
    checks = mocap_checks(FOUR, _mocap(bodies))
    assert len(_failures(checks)) == 4
    assert "set mocap.up_axis: y" in (_frame(checks, "cf1").fix or "")


def test_the_right_up_axis_is_not_second_guessed() -> None:
    assert streamed_up_axis(FOUR, _bodies()) is None
    assert streamed_up_axis(FOUR, _bodies(cf1=(2.0, 2.0, 0.0))) is None


def test_a_body_lying_on_its_side_points_at_the_up_axis() -> None:
    half = math.sqrt(0.5)
    bodies = tuple(
        dataclasses.replace(b, quaternion=(half, 0.0, 0.0, half)) if b.name == "cf3" else b
        for b in _bodies()
    )
    check = _frame(mocap_checks(FOUR, _mocap(bodies)), "cf3")
    assert check.status is Status.FAIL
    assert "z axis lies horizontal" in check.detail


def test_swapped_body_names_are_named() -> None:
    starts = {v.name: v.start for v in FOUR.vehicles}
    checks = mocap_checks(FOUR, _mocap(_bodies(cf1=starts["cf2"], cf2=starts["cf1"])))
    check = _frame(checks, "cf1")
    assert check.status is Status.FAIL
    assert "sits at cf2's start" in check.detail
    assert "look swapped" in (check.fix or "")


@pytest.mark.parametrize(
    ("position", "quaternion", "words"),
    [
        ((1.5, -0.5, 0.0), LEVEL, "more than 0.3 m"),
        ((-0.5, -0.5, 0.4), LEVEL, "+0.40 m from its start height"),
        ((-0.5, -0.5, 0.0), (math.sin(math.radians(10)), 0.0, 0.0, math.cos(math.radians(10))),
         "tilted 20°, more than 10°"),
    ],
)  # fmt: skip
def test_off_its_start_off_the_floor_or_tilted_fails(
    position: tuple[float, float, float], quaternion: tuple[float, ...], words: str
) -> None:
    bodies = tuple(
        dataclasses.replace(b, position=position, quaternion=quaternion) if b.name == "cf1" else b
        for b in _bodies()
    )
    check = _frame(mocap_checks(FOUR, _mocap(bodies)), "cf1")
    assert check.status is Status.FAIL
    assert words in check.detail


def _vehicle_lines(name: str, **changes: object) -> list[Check]:
    return vehicle_checks(FOUR, [_vehicle(name, **changes)])


def test_a_silent_vehicle_gets_one_failure_line() -> None:
    (check,) = _vehicle_lines("cf2", answered=False, pings=0, echoes=0)
    assert check.status is Status.FAIL
    assert check.detail == "cf2 on radio://0/80/2M/E7E7E7E702 does not answer"
    assert "switch cf2 on" in (check.fix or "")


def test_a_healthy_vehicle_reports_pings_acks_latency_and_protocol() -> None:
    link, battery, supervisor, toc = _vehicle_lines("cf1")
    assert link.detail == (
        "cf1 on radio://0/80/2M/E7E7E7E701: 20/20 pings answered, acks 100%, latency 2.0 ms, "
        "protocol 12"
    )
    assert battery.detail == "cf1 battery 4.10 V (minimum 3.50 V)"
    assert (supervisor.detail, toc.detail) == ("cf1 supervisor ready to fly", "cf1 TOC cache warm")


@pytest.mark.parametrize(
    ("changes", "status"),
    [({"echoes": 8}, Status.FAIL), ({"acks": 30}, Status.WARN), ({"echoes": 19}, Status.OK)],
)
def test_the_link_quality_thresholds(changes: dict[str, object], status: Status) -> None:
    assert _vehicle_lines("cf1", **changes)[0].status is status


def test_the_battery_threshold_follows_flight_low_battery_v() -> None:
    assert min_battery_v(FOUR) == pytest.approx(FOUR.flight.low_battery_v + 0.4)
    low = _vehicle_lines("cf3", vbat_v=3.3)[1]
    assert (low.status, low.fix) == (Status.FAIL, "charge or swap cf3's battery")
    assert _vehicle_lines("cf3", vbat_v=3.7)[1].status is Status.WARN


def test_a_latched_supervisor_says_power_cycle_or_fix() -> None:
    locked = _vehicle_lines("cf4", supervisor_info=int(SupervisorFlag.IS_LOCKED))[2]
    assert locked.status is Status.FAIL
    assert "power-cycle cf4" in (locked.fix or "")
    assert "--fix" in (locked.fix or "")
    rebooted = _vehicle_lines("cf4", rebooted=True)[2]
    assert rebooted.status is Status.OK
    assert "rebooted over the radio" in rebooted.detail
    still = _vehicle_lines("cf4", rebooted=True, supervisor_info=int(SupervisorFlag.IS_LOCKED))
    assert still[2].status is Status.FAIL
    assert "after a reboot" in still[2].detail


def test_tumbled_fails_and_not_yet_armable_warns() -> None:
    assert _vehicle_lines("cf1", supervisor_info=int(SupervisorFlag.IS_TUMBLED))[2].status is (
        Status.FAIL
    )
    assert _vehicle_lines("cf1", supervisor_info=0)[2].status is Status.WARN


def test_a_cold_toc_cache_is_a_warning() -> None:
    toc = _vehicle_lines("cf1", toc_warm=False, toc_items_fetched=373)[3]
    assert toc.status is Status.WARN
    assert "cold: 373 items downloaded" in toc.detail


def test_a_vehicle_behind_a_missing_dongle_is_not_checked() -> None:
    (check,) = _vehicle_lines("cf3", skipped="its Crazyradio is missing", answered=False)
    assert check.status is Status.WARN
    assert "not checked (its Crazyradio is missing)" in check.detail


def test_an_over_budget_dongle_fails_with_the_budget_s_advice() -> None:
    crowded = loads(
        "radios: [{index: 0}]\nmocap: {server: 'tcp://127.0.0.1:3883', rate_hz: 100}\n"
        "vehicles:\n"
        + "".join(
            f"  - {{name: cf{i}, uri: radio://0/{10 * i}/2M/E7E7E7E70{i}, "
            f"start: [{i / 2}, 0, 0]}}\n"
            for i in range(1, 6)
        )
    )
    checks = radio_plan_checks(crowded, estimate_budget(crowded), Measurements(_usb(), _mocap()))
    (failed,) = _failures(checks)
    assert failed.detail.startswith("radio 0 (PA, offboard): cf1, cf2, cf3, cf4, cf5:")
    assert "over budget" in (failed.fix or "")


def test_two_vehicles_on_one_pipe_are_flagged() -> None:
    shared = dataclasses.replace(FOUR.vehicles[1], uri=FOUR.vehicles[0].uri)
    config = dataclasses.replace(FOUR, vehicles=(FOUR.vehicles[0], shared, *FOUR.vehicles[2:]))
    checks = radio_plan_checks(config, estimate_budget(FOUR), _healthy())
    (failed,) = _failures(checks)
    assert failed.detail == "cf1 and cf2 share channel 80, 2M, address E7E7E7E701"


def test_a_uri_that_answers_but_is_not_configured_is_flagged() -> None:
    stray = RadioUri(0, 80, DataRate.RATE_2M, DEFAULT_ADDRESS)
    measured = dataclasses.replace(_healthy(), strays=(stray,))
    checks = radio_plan_checks(FOUR, estimate_budget(FOUR), measured)
    (warned,) = [c for c in checks if c.status is Status.WARN]
    assert warned.detail.startswith("radio://0/80/2M/E7E7E7E7E7 answers but is not in the config")


def test_the_stray_probe_asks_each_channel_for_its_addresses_and_the_factory_one() -> None:
    assert stray_addresses(FOUR) == {
        (80, int(DataRate.RATE_2M)): (0xE7E7E7E701, 0xE7E7E7E702, DEFAULT_ADDRESS),
        (90, int(DataRate.RATE_2M)): (0xE7E7E7E703, 0xE7E7E7E704, DEFAULT_ADDRESS),
    }


def test_the_report_puts_the_fix_under_a_failure_and_the_verdict_last() -> None:
    checks = [
        Check.ok(Section.USB, "fine"),
        Check.fail(Section.VEHICLES, "cf2 is off", "turn it on"),
    ]
    lines = report_lines(checks, 1.25)
    assert lines[0] == "✔ usb       fine"
    assert lines[1] == "✘ vehicles  cf2 is off"
    assert lines[2].strip() == "fix: turn it on"
    assert lines[3].startswith("NO-GO: 1 passed, 0 warnings, 1 failed in 1.2 s")
    assert report_object(checks, 1.25) == {
        "verdict": "NO-GO",
        "go": False,
        "elapsed_s": 1.25,
        "checks": [
            {"section": "usb", "status": "ok", "detail": "fine", "fix": None},
            {"section": "vehicles", "status": "fail", "detail": "cf2 is off", "fix": "turn it on"},
        ],
    }
