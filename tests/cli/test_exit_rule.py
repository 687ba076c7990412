"""The signal rule of ``fly``: first lands, second stops, later ones change nothing; the exit
code follows the first signal; before the station flies a signal cancels the run."""

from __future__ import annotations

import asyncio
import signal
from dataclasses import dataclass, field
from types import SimpleNamespace

import pytest

from swarmctl.cli.fly_signals import EXIT_SIGNALS, ExitRule, Reaction, SignalExits


@pytest.mark.parametrize(
    ("signum", "code"),
    [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129), (signal.SIGQUIT, 131)],
)
def test_first_lands_second_stops_later_ones_change_nothing(signum: int, code: int) -> None:
    rule = ExitRule()
    assert rule.exit_code is None
    assert rule.on_signal(signum) is Reaction.LAND
    assert rule.on_signal(signal.SIGTERM) is Reaction.STOP_NOW
    assert rule.on_signal(signal.SIGINT) is Reaction.NOTHING
    assert rule.on_signal(signum) is Reaction.NOTHING
    assert rule.exit_code == code  # the first signal decides


def test_every_exit_signal_is_handled() -> None:
    assert set(EXIT_SIGNALS) == {signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT}


@dataclass
class FakeStation:
    flying: bool = True
    requests: list[tuple[bool, str]] = field(default_factory=list)
    config: object = field(
        default_factory=lambda: SimpleNamespace(flight=SimpleNamespace(quit_timeout_s=5.0))
    )

    def request_quit(self, *, immediate: bool, reason: str) -> bool:
        self.requests.append((immediate, reason))
        return self.flying


def test_signals_reach_the_station_by_the_rule(capsys: pytest.CaptureFixture[str]) -> None:
    exits = SignalExits()
    station = FakeStation()
    exits.station = station  # type: ignore[assignment]
    for signum in (signal.SIGHUP, signal.SIGTERM, signal.SIGTERM):
        exits.handle(signum)
    assert station.requests == [(False, "SIGHUP"), (True, "SIGTERM"), (True, "SIGTERM")]
    assert exits.exit_code == 129
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "swarmctl: SIGHUP: landing every vehicle (at most 5 s), then exit; "
        "send it again to stop the motors now",
        "swarmctl: SIGTERM again: stopping the motors now",
        "swarmctl: SIGTERM: the safety stop is already under way",
    ]


async def test_before_the_station_flies_a_signal_cancels_the_run() -> None:
    loop = asyncio.get_running_loop()
    exits = SignalExits()
    exits.station = FakeStation(flying=False)  # type: ignore[assignment]
    task = asyncio.ensure_future(asyncio.sleep(60))
    exits.install(loop, task)  # type: ignore[arg-type]
    try:
        signal.raise_signal(signal.SIGTERM)
        with pytest.raises(asyncio.CancelledError):
            await asyncio.wait_for(task, 10)
    finally:
        for signum in EXIT_SIGNALS:
            loop.remove_signal_handler(signum)
    assert exits.exit_code == 143
