"""A simulated Crazyradio, as a pyusb backend: hand it to ``usb.core.find(backend=...)``.

``SimUsbBackend`` implements ``usb.backend.IBackend`` for 1..N dongles, so our driver — and
cflib's, for that matter — run unchanged against it: enumeration, descriptors and string
descriptors, configuration, interface claiming, vendor control transfers and bulk transfers
(design.md lesson 7). Each dongle's firmware is a ``SimDongle``; its radio reaches the
``AirPeer``s registered in ``swarmctl.sim.air.Air``.

Failures look like libusb's: ``USBError`` with the libusb code and errno — ENODEV after an
unplug, EPIPE for a stalled request, ETIMEDOUT (``USBTimeoutError``) for a read with nothing to
read, EBUSY when another handle has claimed the interface, EACCES when the dongle was built
with ``permission_denied`` (a machine without the udev rule).

Time: every transfer ends at a simulated instant and the backend calls
``clock.sleep_until(end)``; with a ``ManualClock`` that jumps virtual time, with a ``WallClock``
it really waits. One lock serialises the firmware and the peers across all dongles of this
backend (each dongle may be driven from its own thread); the sleeps happen outside the lock.
"""

from __future__ import annotations

import array
import errno
import random
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NoReturn

import usb.backend
import usb.core

from swarmctl.protocol.crazyradio import ENDPOINT_IN, ENDPOINT_OUT, ControlRequest, RadioModel
from swarmctl.radio.timing import DongleTiming, timing_for
from swarmctl.sim.usb.descriptors import (
    ENDPOINTS,
    ConfigurationDescriptor,
    DeviceDescriptor,
    DongleIdentity,
    EndpointDescriptor,
    InterfaceDescriptor,
    device_descriptor,
    get_descriptor,
    interface_descriptor,
)
from swarmctl.sim.usb.dongle import Completion, SimDongle, UsbFailure
from swarmctl.sim.usb.faults import DongleFaults, dongle_faults_from_config
from swarmctl.sim.usb.radio import Transceiver

if TYPE_CHECKING:
    from collections.abc import Sequence
    from contextlib import AbstractContextManager

    from swarmctl.config.schema import StationConfig
    from swarmctl.sim.air import Air
    from swarmctl.sim.clock import SimClock

__all__ = ["SimDongleSpec", "SimUsbBackend", "sim_backend_from_config"]

# libusb error codes and their errno, as usb.backend.libusb1 reports them.
_LIBUSB = {
    UsbFailure.NO_DEVICE: (-4, errno.ENODEV, "No such device (it may have been disconnected)"),
    UsbFailure.STALL: (-9, errno.EPIPE, "Pipe error"),
    UsbFailure.TIMEOUT: (-7, errno.ETIMEDOUT, "Operation timed out"),
    UsbFailure.OVERFLOW: (-8, errno.EOVERFLOW, "Overflow"),
}
_BUSY = (-6, errno.EBUSY, "Resource busy")
_ACCESS = (-3, errno.EACCES, "Access denied (insufficient permissions)")
_INVALID = (-2, errno.EINVAL, "Invalid parameter")
_TYPE_MASK, _TYPE_STANDARD, _TYPE_VENDOR = 0x60, 0x00, 0x40
_GET_DESCRIPTOR = 0x06
_REQUEST_CACHE_SIZE = 256


def _raise(code: tuple[int, int, str]) -> NoReturn:
    backend_code, errno_value, text = code
    if backend_code == _LIBUSB[UsbFailure.TIMEOUT][0]:
        raise usb.core.USBTimeoutError(text, backend_code, errno_value)
    raise usb.core.USBError(text, backend_code, errno_value)


@dataclass(frozen=True, slots=True)
class SimDongleSpec:
    """How to build one simulated dongle."""

    model: RadioModel = RadioModel.PA
    serial: str | None = None
    """Serial number string; None = ``CAFE`` + six hex digits of its index."""
    faults: DongleFaults = field(default_factory=DongleFaults)
    permission_denied: bool = False
    """Opening fails with EACCES, as on Linux without the udev rule."""
    rssi_dbm: int = -45
    """Signal strength of every ack (above −64 dBm sets the power-detector bit)."""
    timing: DongleTiming | None = None
    """None = the model's calibrated timing (``swarmctl.radio.timing``)."""


@dataclass(frozen=True, slots=True)
class _DeviceId:
    """What enumeration yields: a dongle and its enumeration generation."""

    index: int
    generation: int


@dataclass
class _Slot:
    """One dongle on the simulated bus."""

    identity: DongleIdentity
    dongle: SimDongle
    spec: SimDongleSpec
    timing: DongleTiming
    generation: int = 0
    """Bumped when the dongle re-enumerates (bootloader); older handles see "no device"."""
    claimed_by: _Handle | None = None
    configuration: int = 1


@dataclass(eq=False)
class _Handle:
    slot: _Slot
    generation: int


class SimUsbBackend(usb.backend.IBackend):  # type: ignore[misc]  # pyusb ships no types
    """A pyusb backend presenting simulated Crazyradio dongles (see the module docstring)."""

    def __init__(
        self,
        air: Air,
        clock: SimClock,
        dongles: Sequence[SimDongleSpec] = (SimDongleSpec(),),
        *,
        seed: int = 0,
    ) -> None:
        self.air = air
        self.clock = clock
        self._lock = threading.RLock()
        self._slots: list[_Slot] = []
        self._requests: dict[tuple[int, int, int, int, bytes], ControlRequest] = {}
        for index, spec in enumerate(dongles):
            timing = spec.timing or timing_for(spec.model)
            rng = random.Random(f"{seed}/{index}")  # str seeds are stable across runs
            radio = Transceiver(air, timing, spec.faults, rng)
            dongle = SimDongle(
                spec.model, radio, timing,
                unplug_at_s=spec.faults.unplug_at_s, rssi_dbm=spec.rssi_dbm,
            )  # fmt: skip
            serial = spec.serial if spec.serial is not None else f"CAFE{index:06X}"
            identity = DongleIdentity(spec.model, serial, bus=1, address=index + 2)
            self._slots.append(_Slot(identity, dongle, spec, timing))

    @property
    def dongles(self) -> tuple[SimDongle, ...]:
        """The simulated firmwares, in enumeration order (for tests and fault injection)."""
        return tuple(slot.dongle for slot in self._slots)

    @property
    def lock(self) -> AbstractContextManager[bool]:
        """The lock that serialises the simulated air; hold it to read the fleet from another
        thread (the VRPN server's pose source does, in wall-clock runs)."""
        return self._lock

    def unplug(self, index: int) -> None:
        """Pull dongle ``index`` out of the bus now."""
        with self._lock:
            self._slots[index].dongle.unplug(self.clock.now())

    # -- enumeration and descriptors ---------------------------------------------------------

    def _visible(self, slot: _Slot, now: float) -> bool:
        return slot.dongle.present(now)

    def enumerate_devices(self) -> list[_DeviceId]:
        """The dongles currently on the bus."""
        now = self.clock.now()
        with self._lock:
            return [
                _DeviceId(i, slot.generation)
                for i, slot in enumerate(self._slots)
                if self._visible(slot, now)
            ]

    def get_parent(self, dev: _DeviceId) -> None:
        """The simulated dongles hang off no hub."""
        return None

    def get_device_descriptor(self, dev: _DeviceId) -> DeviceDescriptor:
        """The device descriptor; a PA reset into its bootloader reports PID 0x0101."""
        slot = self._slots[dev.index]
        return device_descriptor(slot.identity, bootloader=slot.generation > 0)

    def get_configuration_descriptor(self, dev: _DeviceId, config: int) -> ConfigurationDescriptor:
        """Configuration 0 is the only one."""
        if config != 0:
            raise IndexError(config)
        return ConfigurationDescriptor()

    def get_interface_descriptor(
        self, dev: _DeviceId, intf: int, alt: int, config: int
    ) -> InterfaceDescriptor:
        """Interface 0, alternate setting 0 is the only one."""
        if (intf, alt, config) != (0, 0, 0):
            raise IndexError((intf, alt, config))
        return interface_descriptor(self._slots[dev.index].identity)

    def get_endpoint_descriptor(
        self, dev: _DeviceId, ep: int, intf: int, alt: int, config: int
    ) -> EndpointDescriptor:
        """Endpoint 0 is bulk IN 0x81, endpoint 1 is bulk OUT 0x01."""
        if (intf, alt, config) != (0, 0, 0) or not 0 <= ep < len(ENDPOINTS):
            raise IndexError((ep, intf, alt, config))
        return EndpointDescriptor(ENDPOINTS[ep])

    # -- handles -----------------------------------------------------------------------------

    def _live(self, handle: _Handle, now: float) -> _Slot:
        slot = handle.slot
        if handle.generation != slot.generation or not slot.dongle.present(now):
            _raise(_LIBUSB[UsbFailure.NO_DEVICE])
        return slot

    def open_device(self, dev: _DeviceId) -> _Handle:
        """Open a dongle (EACCES when built with ``permission_denied``)."""
        slot = self._slots[dev.index]
        with self._lock:
            self._live(_Handle(slot, dev.generation), self.clock.now())
            if slot.spec.permission_denied:
                _raise(_ACCESS)
            return _Handle(slot, slot.generation)

    def close_device(self, dev_handle: _Handle) -> None:
        """Close a handle; never fails, like libusb_close."""
        with self._lock:
            if dev_handle.slot.claimed_by is dev_handle:
                dev_handle.slot.claimed_by = None

    def _standard(self, dev_handle: _Handle) -> _Slot:
        """Run a cheap standard request's timing and presence check."""
        with self._lock:
            now = self.clock.now()
            slot = self._live(dev_handle, now)
        self.clock.sleep_until(now + slot.timing.standard_request_s)
        return slot

    def set_configuration(self, dev_handle: _Handle, config_value: int) -> None:
        """Select configuration 1 (or 0, unconfigured)."""
        slot = self._standard(dev_handle)
        if config_value not in (0, 1):
            _raise(_INVALID)
        slot.configuration = config_value

    def get_configuration(self, dev_handle: _Handle) -> int:
        """The active configuration value."""
        return self._standard(dev_handle).configuration

    def set_interface_altsetting(self, dev_handle: _Handle, intf: int, altsetting: int) -> None:
        """Only interface 0 / alternate setting 0 exists."""
        self._standard(dev_handle)
        if (intf, altsetting) != (0, 0):
            _raise(_INVALID)

    def claim_interface(self, dev_handle: _Handle, intf: int) -> None:
        """Claim interface 0; EBUSY when another handle holds it."""
        with self._lock:
            slot = self._live(dev_handle, self.clock.now())
            if intf != 0:
                _raise(_INVALID)
            if slot.claimed_by is not None and slot.claimed_by is not dev_handle:
                _raise(_BUSY)
            slot.claimed_by = dev_handle

    def release_interface(self, dev_handle: _Handle, intf: int) -> None:
        """Release interface 0."""
        with self._lock:
            if dev_handle.slot.claimed_by is dev_handle:
                dev_handle.slot.claimed_by = None

    def clear_halt(self, dev_handle: _Handle, ep: int) -> None:
        """Nothing ever halts a bulk endpoint here; only presence is checked."""
        self._standard(dev_handle)

    def reset_device(self, dev_handle: _Handle) -> None:
        """Port reset: stale IN data is flushed; a PA in its bootloader re-enumerates."""
        with self._lock:
            now = self.clock.now()
            slot = self._live(dev_handle, now)
            slot.dongle.flush_in()
            slot.claimed_by = None
            if slot.dongle.in_bootloader:
                slot.generation += 1
        self.clock.sleep_until(now + slot.timing.reset_s)

    def is_kernel_driver_active(self, dev_handle: _Handle, intf: int) -> bool:
        """No kernel driver binds a vendor-class interface."""
        return False

    def detach_kernel_driver(self, dev_handle: _Handle, intf: int) -> None:
        """Nothing to detach."""

    def attach_kernel_driver(self, dev_handle: _Handle, intf: int) -> None:
        """Nothing to attach."""

    # -- transfers ---------------------------------------------------------------------------

    def _complete(self, done: Completion) -> Completion:
        """Sleep until the transfer ends, then raise its USB failure, if any."""
        self.clock.sleep_until(done.end)
        if done.failure is not None:
            _raise(_LIBUSB[done.failure])
        return done

    def bulk_write(
        self, dev_handle: _Handle, ep: int, intf: int, data: array.array[int], timeout: int
    ) -> int:
        """Bulk OUT to EP 0x01: one radio packet (or an inline frame)."""
        with self._lock:
            now = self.clock.now()
            slot = self._live(dev_handle, now)
            if ep != ENDPOINT_OUT:
                _raise(_INVALID)
            done = slot.dongle.bulk_out(bytes(data), now)
        return self._complete(done).written

    def bulk_read(
        self, dev_handle: _Handle, ep: int, intf: int, buff: array.array[int], timeout: int
    ) -> int:
        """Bulk IN from EP 0x81: the status byte and the ack payload, when there is one."""
        with self._lock:
            now = self.clock.now()
            slot = self._live(dev_handle, now)
            if ep != ENDPOINT_IN:
                _raise(_INVALID)
            done = slot.dongle.bulk_in(len(buff), timeout / 1000.0, now)
        data = self._complete(done).data
        buff[: len(data)] = array.array("B", data)
        return len(data)

    def ctrl_transfer(
        self,
        dev_handle: _Handle,
        bmRequestType: int,  # noqa: N803 - pyusb's parameter names
        bRequest: int,  # noqa: N803
        wValue: int,  # noqa: N803
        wIndex: int,  # noqa: N803
        data: array.array[int],
        timeout: int,
    ) -> int:
        """A control transfer: GET_DESCRIPTOR is answered here, vendor requests by the firmware."""
        kind = bmRequestType & _TYPE_MASK
        if kind == _TYPE_STANDARD and bRequest == _GET_DESCRIPTOR and bmRequestType & 0x80:
            slot = self._standard(dev_handle)
            answer = get_descriptor(slot.identity, wValue, wIndex)
            if answer is None:
                _raise(_LIBUSB[UsbFailure.STALL])
            answer = answer[: len(data)]
            data[: len(answer)] = array.array("B", answer)
            return len(answer)
        if kind != _TYPE_VENDOR:
            self._standard(dev_handle)
            _raise(_LIBUSB[UsbFailure.STALL])
        # A PA switching between its vehicles sends the same few requests over and over, and a
        # request record is immutable: build each distinct one once.
        key = (bmRequestType, bRequest, wValue, wIndex, bytes(data))
        request = self._requests.get(key)
        if request is None:
            if len(self._requests) >= _REQUEST_CACHE_SIZE:
                self._requests.clear()  # a software scan walks every channel: stay bounded
            if bmRequestType & 0x80:
                request = ControlRequest.vendor_in(bRequest, len(data), wValue, wIndex)
            else:
                request = ControlRequest.vendor_out(bRequest, wValue, wIndex, key[4])
            self._requests[key] = request
        with self._lock:
            now = self.clock.now()
            slot = self._live(dev_handle, now)
            done = slot.dongle.vendor_request(request, now)
        answered = self._complete(done)
        if request.is_in:
            data[: len(answered.data)] = array.array("B", answered.data)
            return len(answered.data)
        return len(request.data)


def sim_backend_from_config(config: StationConfig, air: Air, clock: SimClock) -> SimUsbBackend:
    """One simulated dongle per configured radio, in radio order, with its model and faults.

    Radio index ``n`` becomes the ``n``-th enumerated dongle, so index-based URIs resolve as
    they would on a machine with the dongles plugged in that order; a gap in the indices gets
    an idle dongle.
    """
    specs = []
    by_index = {radio.index: radio for radio in config.radios}
    for index in range(max(by_index, default=-1) + 1):
        radio = by_index.get(index)
        if radio is None:  # an index gap: an idle dongle keeps later indices where they belong
            specs.append(SimDongleSpec(model=RadioModel(config.sim.model_of(index))))
            continue
        faults = dongle_faults_from_config(config.sim.faults, config.vehicles_on(index), index)
        specs.append(
            SimDongleSpec(
                model=RadioModel(config.sim.model_of(index)), serial=radio.serial, faults=faults
            )
        )
    return SimUsbBackend(air, clock, specs, seed=config.sim.seed)
