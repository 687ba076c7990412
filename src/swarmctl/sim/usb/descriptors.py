"""USB descriptors of a simulated Crazyradio, as pyusb reads them and as the wire carries them.

pyusb builds its ``Device``/``Configuration``/``Interface``/``Endpoint`` objects from backend
descriptor objects whose attributes carry the USB field names; string descriptors (serial,
product, manufacturer) it fetches with a GET_DESCRIPTOR control transfer. Both views come from
one ``DongleIdentity``. Values follow crtp.md §1.1: VID/PID 0x1915/0x7777, bcdDevice = firmware
version, one configuration, one vendor interface (class 0xFF), bulk EP 0x81 IN and 0x01 OUT of
64 bytes, EP0 of 64 bytes, full speed.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from swarmctl.protocol.crazyradio import (
    BOOTLOADER_PRODUCT_ID,
    CRAZYRADIO_PRODUCT_ID,
    CRAZYRADIO_VENDOR_ID,
    ENDPOINT_IN,
    ENDPOINT_OUT,
    USB_MAX_PACKET,
    RadioModel,
)

__all__ = [
    "ENDPOINTS",
    "ConfigurationDescriptor",
    "DeviceDescriptor",
    "DongleIdentity",
    "EndpointDescriptor",
    "InterfaceDescriptor",
    "device_descriptor",
    "get_descriptor",
    "interface_descriptor",
]

DESC_DEVICE = 1
DESC_CONFIGURATION = 2
DESC_STRING = 3
_LANGID_EN_US = 0x0409
#: libusb's code for a full-speed (12 Mbit/s) device.
_SPEED_FULL = 2
_STRING_MANUFACTURER, _STRING_PRODUCT, _STRING_SERIAL = 1, 2, 3


@dataclass(frozen=True, slots=True)
class DongleIdentity:
    """Who a simulated dongle says it is on the bus."""

    model: RadioModel
    serial: str
    bus: int = 1
    address: int = 1
    port_number: int = 1

    @property
    def bcd_device(self) -> int:
        """Firmware version in bcdDevice: PA 99.55 (the source descriptor), CR2 5.4."""
        return 0x0504 if self.model is RadioModel.CR2 else 0x9955

    @property
    def product(self) -> str:
        """The product string descriptor."""
        return "Crazyradio 2.0" if self.model is RadioModel.CR2 else "Crazyradio PA USB Dongle"

    @property
    def manufacturer(self) -> str:
        """The manufacturer string descriptor."""
        return "Bitcraze AB"

    def strings(self) -> dict[int, str]:
        """String descriptors by index."""
        return {
            _STRING_MANUFACTURER: self.manufacturer,
            _STRING_PRODUCT: self.product,
            _STRING_SERIAL: self.serial,
        }


@dataclass
class DeviceDescriptor:
    """The fields pyusb copies onto ``usb.core.Device``."""

    idVendor: int  # noqa: N815 - USB field names, as pyusb reads them
    idProduct: int  # noqa: N815
    bcdDevice: int  # noqa: N815
    bus: int
    address: int
    port_number: int
    port_numbers: tuple[int, ...]
    bLength: int = 18  # noqa: N815
    bDescriptorType: int = DESC_DEVICE  # noqa: N815
    bcdUSB: int = 0x0200  # noqa: N815
    bDeviceClass: int = 0  # noqa: N815
    bDeviceSubClass: int = 0  # noqa: N815
    bDeviceProtocol: int = 0  # noqa: N815
    bMaxPacketSize0: int = USB_MAX_PACKET  # noqa: N815
    iManufacturer: int = _STRING_MANUFACTURER  # noqa: N815
    iProduct: int = _STRING_PRODUCT  # noqa: N815
    iSerialNumber: int = _STRING_SERIAL  # noqa: N815
    bNumConfigurations: int = 1  # noqa: N815
    speed: int = _SPEED_FULL


@dataclass
class ConfigurationDescriptor:
    """Configuration 1: one interface, bus powered, 100 mA."""

    bLength: int = 9  # noqa: N815
    bDescriptorType: int = DESC_CONFIGURATION  # noqa: N815
    wTotalLength: int = 9 + 9 + 7 + 7  # noqa: N815
    bNumInterfaces: int = 1  # noqa: N815
    bConfigurationValue: int = 1  # noqa: N815
    iConfiguration: int = 0  # noqa: N815
    bmAttributes: int = 0x80  # noqa: N815
    bMaxPower: int = 50  # noqa: N815
    extra_descriptors: list[int] = field(default_factory=list)


@dataclass
class InterfaceDescriptor:
    """Interface 0: vendor specific, two bulk endpoints."""

    bInterfaceSubClass: int  # noqa: N815
    bLength: int = 9  # noqa: N815
    bDescriptorType: int = 4  # noqa: N815
    bInterfaceNumber: int = 0  # noqa: N815
    bAlternateSetting: int = 0  # noqa: N815
    bNumEndpoints: int = 2  # noqa: N815
    bInterfaceClass: int = 0xFF  # noqa: N815
    bInterfaceProtocol: int = 0  # noqa: N815
    iInterface: int = 0  # noqa: N815
    extra_descriptors: list[int] = field(default_factory=list)


@dataclass
class EndpointDescriptor:
    """One bulk endpoint of 64 bytes."""

    bEndpointAddress: int  # noqa: N815
    bLength: int = 7  # noqa: N815
    bDescriptorType: int = 5  # noqa: N815
    bmAttributes: int = 0x02  # noqa: N815 - bulk
    wMaxPacketSize: int = USB_MAX_PACKET  # noqa: N815
    bInterval: int = 0  # noqa: N815
    bRefresh: int = 0  # noqa: N815
    bSynchAddress: int = 0  # noqa: N815
    extra_descriptors: list[int] = field(default_factory=list)


ENDPOINTS = (ENDPOINT_IN, ENDPOINT_OUT)


def device_descriptor(identity: DongleIdentity, *, bootloader: bool = False) -> DeviceDescriptor:
    """The device descriptor (the PA's bootloader answers with PID 0x0101)."""
    return DeviceDescriptor(
        idVendor=CRAZYRADIO_VENDOR_ID,
        idProduct=BOOTLOADER_PRODUCT_ID if bootloader else CRAZYRADIO_PRODUCT_ID,
        bcdDevice=identity.bcd_device,
        bus=identity.bus,
        address=identity.address,
        port_number=identity.port_number,
        port_numbers=(identity.port_number,),
    )


def interface_descriptor(identity: DongleIdentity) -> InterfaceDescriptor:
    """Interface 0; the PA uses subclass 0xFF, the CR2 subclass 0 (crtp.md §1.1)."""
    return InterfaceDescriptor(bInterfaceSubClass=0 if identity.model is RadioModel.CR2 else 0xFF)


_DEVICE_BYTES = struct.Struct("<BBHBBBBHHHBBBB")
_CONFIG_BYTES = struct.Struct("<BBHBBBBB")
_INTERFACE_BYTES = struct.Struct("<BBBBBBBBB")
_ENDPOINT_BYTES = struct.Struct("<BBBBHB")


def _string_bytes(text: str) -> bytes:
    encoded = text.encode("utf-16-le")
    return bytes((2 + len(encoded), DESC_STRING)) + encoded


def get_descriptor(identity: DongleIdentity, value: int, langid: int) -> bytes | None:
    """The bytes a GET_DESCRIPTOR request returns; None when the device would stall."""
    kind, index = value >> 8, value & 0xFF
    if kind == DESC_STRING:
        if index == 0:
            return bytes((4, DESC_STRING)) + _LANGID_EN_US.to_bytes(2, "little")
        text = identity.strings().get(index)
        if text is None or langid != _LANGID_EN_US:
            return None
        return _string_bytes(text)
    if kind == DESC_DEVICE:
        d = device_descriptor(identity)
        return _DEVICE_BYTES.pack(
            d.bLength, d.bDescriptorType, d.bcdUSB, d.bDeviceClass, d.bDeviceSubClass,
            d.bDeviceProtocol, d.bMaxPacketSize0, d.idVendor, d.idProduct, d.bcdDevice,
            d.iManufacturer, d.iProduct, d.iSerialNumber, d.bNumConfigurations,
        )  # fmt: skip
    if kind == DESC_CONFIGURATION and index == 0:
        c, i = ConfigurationDescriptor(), interface_descriptor(identity)
        out = _CONFIG_BYTES.pack(
            c.bLength, c.bDescriptorType, c.wTotalLength, c.bNumInterfaces,
            c.bConfigurationValue, c.iConfiguration, c.bmAttributes, c.bMaxPower,
        )  # fmt: skip
        out += _INTERFACE_BYTES.pack(
            i.bLength, i.bDescriptorType, i.bInterfaceNumber, i.bAlternateSetting,
            i.bNumEndpoints, i.bInterfaceClass, i.bInterfaceSubClass, i.bInterfaceProtocol,
            i.iInterface,
        )  # fmt: skip
        for address in ENDPOINTS:
            e = EndpointDescriptor(address)
            out += _ENDPOINT_BYTES.pack(
                e.bLength, e.bDescriptorType, e.bEndpointAddress, e.bmAttributes,
                e.wMaxPacketSize, e.bInterval,
            )  # fmt: skip
        return out
    return None
