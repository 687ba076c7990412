"""The link layer's vocabulary: link states, queue priorities, job kinds and ``LinkConfig``.

Kept apart from the link and the scheduler so both (and their users) can import it cheaply.
The defaults are chosen against the firmware's timers (crtp.md §2.4, §4.3) and cflib's
habits (crtp.md §2.5): see each field.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.config.schema import FlightConfig

__all__ = ["ONBOARD_KEEPALIVE_S", "POLL_LEVEL", "JobKind", "LinkConfig", "LinkState", "Priority"]


class LinkState(enum.Enum):
    """Where a vehicle link stands."""

    CONNECTING = "connecting"
    READY = "ready"
    LOST = "lost"


class Priority(enum.IntEnum):
    """Queue priority, highest first: e-stop > setpoints > param/log traffic (> polling)."""

    EMERGENCY = 0
    SETPOINT = 1
    NORMAL = 2


#: Level of the keep-alive / downlink polls: below every queue.
POLL_LEVEL = 3

#: ``keepalive_s`` for onboard mode: no setpoint stream needs the 500 ms watchdog's margin and
#: the mocap broadcasts keep the 1 s radio-activity timer alive (crtp.md §2.4, §4.3), so each
#: vehicle needs a unicast only for its telemetry, twice a second — what the onboard budget
#: counts (``radio.budget.ONBOARD_POLL_HZ_PER_VEHICLE``). With the default 0.1 s, 17 vehicles
#: on a PA would need 170 keep-alives/s beside the broadcasts (tools/bench/bench_onboard.py).
ONBOARD_KEEPALIVE_S = 0.5


class JobKind(enum.Enum):
    """What a transmission is for."""

    SETPOINT = "setpoint"
    PACKET = "packet"
    POLL = "poll"
    HANDSHAKE = "handshake"


@dataclass(frozen=True, slots=True)
class LinkConfig:
    """Knobs of the link layer; the defaults keep every firmware timer happy (crtp.md §2.4)."""

    link_lost_after: int = 20
    """Consecutive failed transactions before a link is LOST (``FlightConfig.link_lost_after``)."""
    reconnect_interval_s: float = 0.5
    keepalive_s: float = 0.1
    """Longest silence towards a vehicle; far below the firmware's 500 ms setpoint watchdog
    and 1 s radio-activity rule (crtp.md §2.4, §4.3)."""
    poll_interval_max_s: float = 0.02
    """Idle polls back off up to this interval while only empty acks come back."""
    safelink: bool = True
    """Handshake safelink (exactly-once both ways, crtp.md §2.5); False = plain ESB."""
    handshake_attempts: int = 10
    """Acked handshakes without the echo before falling back to plain ESB (cflib tries 10)."""
    burst: int = 8
    """Param/log/poll transactions one vehicle may get in a row before the next one's turn
    (saves the ≈1 ms address switch of a PA, crtp.md §12; setpoints still preempt each; 1 in
    CR2 inline mode, where a switch is free)."""
    queue_size: int = 64
    """Per priority and vehicle, and for broadcasts."""
    receive_queue_size: int = 256
    stats_window: int = 500
    """Transactions the ack rate and latency percentiles are computed over."""
    rate_window_s: float = 1.0
    """Seconds the packet and setpoint rates are computed over."""
    stop_repeats: int = 3
    stop_timeout_s: float = 0.5

    @classmethod
    def from_flight(cls, flight: FlightConfig, **overrides: float | int | bool) -> LinkConfig:
        """The defaults with the station's ``link_lost_after`` (and any overrides).

        Raises:
            TypeError: for an override that is not a field.
        """
        values: dict[str, float | int | bool] = {"link_lost_after": flight.link_lost_after}
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]  # field names are checked by the call
