"""The Crazyradio USB protocol, sans-IO: vendor requests, status bytes, inline frames, scans.

Everything the host and the dongle exchange over USB is built or parsed here, so the pyusb
driver (``swarmctl.radio.crazyradio``) and the simulated dongle (``swarmctl.sim.usb``) share one
definition of every byte (crtp.md §1). Nothing here does IO.

Model identification rule (documented because no firmware reports "I am a PA"): the product
string wins when it names the model ("Crazyradio 2.0" → CR2, "... PA ..." → PA); otherwise the
bcdDevice major byte decides: 0x00 (Crazyradio 0.x firmware) and 0x99 (the PA development
version 99.55) are PA, any other major (CR2 firmware 1.x-5.x and later) is CR2 (crtp.md §1.1,
§1.7, §1.9).
"""

from swarmctl.protocol.crazyradio.frames import (
    InlineAckFrame,
    InlineOutFrame,
    RadioAck,
    RadioStatus,
    ScanResult,
)
from swarmctl.protocol.crazyradio.requests import (
    BOOTLOADER_PRODUCT_ID,
    CR2_MAX_CHANNEL,
    CRAZYRADIO_PRODUCT_ID,
    CRAZYRADIO_VENDOR_ID,
    ENDPOINT_IN,
    ENDPOINT_OUT,
    MAX_ARC,
    MAX_CHANNEL,
    MAX_RADIO_PAYLOAD,
    MAX_SCAN_CHANNELS,
    REQUEST_TYPE_VENDOR_IN,
    REQUEST_TYPE_VENDOR_OUT,
    USB_MAX_PACKET,
    ControlRequest,
    InlineMode,
    RadioModel,
    RadioPower,
    RadioVersion,
    VendorRequest,
    ard_ack_bytes,
    ard_delay_us,
    ard_value_for_ack_bytes,
    ard_value_for_delay_us,
    decode_address,
    encode_address,
    identify_model,
    pa_ard_delay_for_ack_bytes,
)

__all__ = [
    "BOOTLOADER_PRODUCT_ID",
    "CR2_MAX_CHANNEL",
    "CRAZYRADIO_PRODUCT_ID",
    "CRAZYRADIO_VENDOR_ID",
    "ENDPOINT_IN",
    "ENDPOINT_OUT",
    "MAX_ARC",
    "MAX_CHANNEL",
    "MAX_RADIO_PAYLOAD",
    "MAX_SCAN_CHANNELS",
    "REQUEST_TYPE_VENDOR_IN",
    "REQUEST_TYPE_VENDOR_OUT",
    "USB_MAX_PACKET",
    "ControlRequest",
    "InlineAckFrame",
    "InlineMode",
    "InlineOutFrame",
    "RadioAck",
    "RadioModel",
    "RadioPower",
    "RadioStatus",
    "RadioVersion",
    "ScanResult",
    "VendorRequest",
    "ard_ack_bytes",
    "ard_delay_us",
    "ard_value_for_ack_bytes",
    "ard_value_for_delay_us",
    "decode_address",
    "encode_address",
    "identify_model",
    "pa_ard_delay_for_ack_bytes",
]
