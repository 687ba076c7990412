"""The one exception tree of swarmctl.

Every error a user can cause (bad config, unplugged dongle, dead mocap server, malformed bytes)
is a ``SwarmctlError``; the CLI turns it into one red line. Foreign exceptions are translated at
the boundary where they arise, always chained with ``raise ... from exc`` so ``--debug`` still
shows the cause (the USB boundary's ``translated()`` in ``radio.crazyradio`` is one).
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "DecodeError",
    "EncodeError",
    "IllegalTransition",
    "LinkLost",
    "MocapError",
    "MocapUnreachable",
    "ProtocolError",
    "RadioBusy",
    "RadioError",
    "RadioNotFound",
    "RadioPermissionError",
    "RadioTimeout",
    "RadioUnplugged",
    "ScriptError",
    "SwarmctlError",
]


class SwarmctlError(Exception):
    """Root of every error swarmctl raises on purpose."""


class ConfigError(SwarmctlError, ValueError):
    """A configuration file is missing, unreadable or invalid; the message names the key path."""


class ScriptError(SwarmctlError, ValueError):
    """A flight script is invalid; the message names the file and the step."""


class ProtocolError(SwarmctlError):
    """A peer broke a wire protocol (CRTP, Crazyradio USB, VRPN)."""


class DecodeError(ProtocolError, ValueError):
    """Bytes could not be decoded; the message gives the expected and the actual value."""


class EncodeError(ProtocolError, ValueError):
    """A record cannot be put on the wire: a field does not fit its wire type or a size limit."""


class RadioError(SwarmctlError):
    """Something went wrong with a Crazyradio dongle or the link through it."""


class RadioNotFound(RadioError):
    """No dongle matches the requested index or serial."""


class RadioBusy(RadioError):
    """The dongle is claimed by another program."""


class RadioPermissionError(RadioError, PermissionError):
    """The operating system refused access to the dongle (usually a missing udev rule)."""


class RadioTimeout(RadioError, TimeoutError):
    """A USB transfer to the dongle did not complete in time."""


class RadioUnplugged(RadioError):
    """The dongle disappeared from the bus while in use."""


class LinkLost(RadioError):
    """A vehicle stopped answering over the radio."""


class MocapError(SwarmctlError):
    """The motion-capture source failed (unreachable server, unknown body, broken stream)."""


class MocapUnreachable(MocapError, ConnectionError):
    """The motion-capture server could not be reached."""


class IllegalTransition(SwarmctlError):
    """A flight-state machine rejected an event that is not allowed in its current state."""
