"""The pyusb boundary of the Crazyradio driver: backends, enumeration, error translation.

Every pyusb error becomes a ``RadioError`` chained ``from`` it, chosen by errno / libusb code
(design.md lesson 11): ENODEV → ``RadioUnplugged``, ETIMEDOUT → ``RadioTimeout``, EBUSY →
``RadioBusy``, EACCES → ``RadioPermissionError`` with the udev rule, and a pipe or IO error is
an unplug when the dongle no longer enumerates, a stalled request otherwise.
"""

from __future__ import annotations

import errno
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import libusb_package
import usb.core
import usb.util

from swarmctl.errors import (
    RadioBusy,
    RadioError,
    RadioNotFound,
    RadioPermissionError,
    RadioTimeout,
    RadioUnplugged,
)
from swarmctl.protocol.crazyradio import (
    CRAZYRADIO_PRODUCT_ID,
    CRAZYRADIO_VENDOR_ID,
    RadioModel,
    RadioVersion,
    identify_model,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

__all__ = [
    "PYUSB_ERRORS",
    "UDEV_RULE",
    "CrazyradioInfo",
    "default_backend",
    "describe",
    "find_crazyradios",
    "find_devices",
    "select_device",
    "still_present",
    "translate_error",
    "translated",
]

#: The rule that lets non-root users open the dongle (``/etc/udev/rules.d/99-crazyradio.rules``).
UDEV_RULE = (
    'SUBSYSTEM=="usb", ATTRS{idVendor}=="1915", ATTRS{idProduct}=="7777", '
    'MODE="0664", GROUP="plugdev"'
)
_PERMISSION_HINT = (
    f"the operating system refused access to the Crazyradio; add the udev rule {UDEV_RULE} "
    "to /etc/udev/rules.d/99-crazyradio.rules, run 'sudo udevadm control --reload-rules && "
    "sudo udevadm trigger', replug the dongle and make sure you are in the plugdev group"
)
_NO_DEVICE_CODE = -4  # LIBUSB_ERROR_NO_DEVICE


@dataclass(frozen=True, slots=True)
class CrazyradioInfo:
    """One dongle found on the bus, as ``find_crazyradios`` reports it."""

    index: int
    serial: str | None
    """None when the string could not be read (usually missing permissions)."""
    version: RadioVersion
    model: RadioModel
    bus: int | None = None
    address: int | None = None


def default_backend() -> object:
    """libusb-1.0 from ``libusb_package``, the default pyusb backend.

    Raises:
        RadioNotFound: when the library cannot be loaded.
    """
    backend = libusb_package.get_libusb1_backend()
    if backend is None:
        raise RadioNotFound("no libusb backend could be loaded (is libusb-1.0 installed?)")
    return backend


def _usb_error(exc: usb.core.USBError, what: str, present: Callable[[], bool]) -> RadioError:
    """The swarmctl error for a pyusb error, decided by its errno / libusb code."""
    code = exc.errno
    if isinstance(exc, usb.core.USBTimeoutError) or code == errno.ETIMEDOUT:
        return RadioTimeout(f"{what}: the Crazyradio did not answer in time")
    if code == errno.ENODEV or exc.backend_error_code == _NO_DEVICE_CODE:
        return RadioUnplugged(f"{what}: the Crazyradio was unplugged")
    if code == errno.EBUSY:
        return RadioBusy(f"{what}: the Crazyradio is in use by another program")
    if code == errno.EACCES:
        return RadioPermissionError(f"{what}: {_PERMISSION_HINT}")
    if code in (errno.EPIPE, errno.EIO) and not present():
        return RadioUnplugged(f"{what}: the Crazyradio was unplugged ({exc})")
    if code == errno.EPIPE:
        return RadioError(f"{what}: the Crazyradio refused the request (USB stall)")
    return RadioError(f"{what}: USB error {exc}")


#: The pyusb exceptions ``translate_error`` turns into ``RadioError``s.
PYUSB_ERRORS = (usb.core.USBError, usb.core.NoBackendError)


def translate_error(
    exc: BaseException, what: str, present: Callable[[], bool] = lambda: True
) -> RadioError:
    """The ``RadioError`` for one of ``PYUSB_ERRORS`` (raise it ``from exc``).

    The per-transfer paths of the driver catch ``PYUSB_ERRORS`` themselves and call this: a
    ``with translated(...)`` block costs a generator and a context manager per transfer.
    """
    if isinstance(exc, usb.core.USBError):
        return _usb_error(exc, what, present)
    return RadioNotFound(f"{what}: no USB backend available")


@contextmanager
def translated(what: str, present: Callable[[], bool] = lambda: True) -> Iterator[None]:
    """Turn pyusb errors raised inside the block into ``RadioError``s (design.md lesson 11)."""
    try:
        yield
    except PYUSB_ERRORS as exc:
        raise translate_error(exc, what, present) from exc


def _read_string(device: Any, index: int) -> str | None:
    """A string descriptor, or None when the device will not say (no permission, no langid)."""
    try:
        text = usb.util.get_string(device, index)
    except (usb.core.USBError, ValueError):
        return None
    return text if isinstance(text, str) else None


def find_devices(backend: object) -> list[Any]:
    """The pyusb devices with the Crazyradio VID/PID, in enumeration order.

    Raises:
        RadioError: when enumeration fails.
    """
    with translated("looking for Crazyradios"):
        found = usb.core.find(
            find_all=True, idVendor=CRAZYRADIO_VENDOR_ID, idProduct=CRAZYRADIO_PRODUCT_ID,
            backend=backend,
        )  # fmt: skip
        return list(found)


def describe(index: int, device: Any) -> CrazyradioInfo:
    """Identify one enumerated dongle (serial, version, model)."""
    serial = _read_string(device, device.iSerialNumber)
    product = _read_string(device, device.iProduct)
    bcd = int(device.bcdDevice)
    return CrazyradioInfo(
        index, serial, RadioVersion(bcd), identify_model(bcd, product), device.bus, device.address
    )


def find_crazyradios(backend: object | None = None) -> list[CrazyradioInfo]:
    """Every Crazyradio on the bus, in enumeration order (the order URIs index them).

    ``backend`` is any pyusb backend object (the simulator's ``SimUsbBackend``, for one);
    None means libusb from ``libusb_package``.

    Raises:
        RadioNotFound: when no USB backend can be loaded.
    """
    backend = default_backend() if backend is None else backend
    return [describe(i, device) for i, device in enumerate(find_devices(backend))]


def select_device(
    backend: object, index: int | None, serial: str | None
) -> tuple[Any, CrazyradioInfo]:
    """The pyusb device to open: by serial, else by index (default 0).

    Raises:
        ValueError: when both an index and a serial are given.
        RadioNotFound: when no dongle matches.
    """
    if index is not None and serial is not None:
        raise ValueError("give a dongle index or a serial, not both")
    devices = find_devices(backend)
    infos = [describe(i, device) for i, device in enumerate(devices)]
    if serial is not None:
        chosen = [info for info in infos if info.serial == serial]
        if not chosen:
            seen = ", ".join(str(info.serial) for info in infos) or "none"
            raise RadioNotFound(f"no Crazyradio with serial {serial} (found: {seen})")
        return devices[chosen[0].index], chosen[0]
    position = 0 if index is None else index
    if not 0 <= position < len(devices):
        raise RadioNotFound(
            f"no Crazyradio with index {position} ({len(devices)} found, VID 1915 PID 7777)"
        )
    return devices[position], infos[position]


def still_present(backend: object, info: CrazyradioInfo) -> bool:
    """Whether the dongle ``info`` describes still enumerates at its bus address."""
    try:
        found = usb.core.find(
            backend=backend, idVendor=CRAZYRADIO_VENDOR_ID,
            custom_match=lambda d: (d.bus, d.address) == (info.bus, info.address),
        )  # fmt: skip
    except usb.core.USBError:
        return False
    return found is not None
