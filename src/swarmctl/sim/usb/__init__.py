"""The simulated Crazyradio at the pyusb level: descriptors, registers, radio, timing, faults.

Only ``backend`` touches pyusb; the others are pure models over ``now``. Names are imported
lazily, so the pure models can be used without loading pyusb.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.lazy import lazy_exports

if TYPE_CHECKING:
    from swarmctl.radio.timing import (
        CR2_TIMING,
        PA_TIMING,
        DongleTiming,
        datasheet_max_ack_bytes,
        on_air_s,
        timing_for,
    )
    from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend, sim_backend_from_config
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
    from swarmctl.sim.usb.dongle import Completion, DongleRegisters, SimDongle, UsbFailure
    from swarmctl.sim.usb.faults import DongleFaults, LinkFaults, dongle_faults_from_config
    from swarmctl.sim.usb.radio import RadioSettings, Transceiver, Transmission

__all__ = [
    "CR2_TIMING",
    "ENDPOINTS",
    "PA_TIMING",
    "Completion",
    "ConfigurationDescriptor",
    "DeviceDescriptor",
    "DongleFaults",
    "DongleIdentity",
    "DongleRegisters",
    "DongleTiming",
    "EndpointDescriptor",
    "InterfaceDescriptor",
    "LinkFaults",
    "RadioSettings",
    "SimDongle",
    "SimDongleSpec",
    "SimUsbBackend",
    "Transceiver",
    "Transmission",
    "UsbFailure",
    "datasheet_max_ack_bytes",
    "device_descriptor",
    "dongle_faults_from_config",
    "get_descriptor",
    "interface_descriptor",
    "on_air_s",
    "sim_backend_from_config",
    "timing_for",
]

#: Exported name → the submodule that defines it.
_HOMES = {
    "CR2_TIMING": "swarmctl.radio.timing",
    "Completion": "swarmctl.sim.usb.dongle",
    "ConfigurationDescriptor": "swarmctl.sim.usb.descriptors",
    "DeviceDescriptor": "swarmctl.sim.usb.descriptors",
    "DongleFaults": "swarmctl.sim.usb.faults",
    "DongleIdentity": "swarmctl.sim.usb.descriptors",
    "DongleRegisters": "swarmctl.sim.usb.dongle",
    "DongleTiming": "swarmctl.radio.timing",
    "ENDPOINTS": "swarmctl.sim.usb.descriptors",
    "EndpointDescriptor": "swarmctl.sim.usb.descriptors",
    "InterfaceDescriptor": "swarmctl.sim.usb.descriptors",
    "LinkFaults": "swarmctl.sim.usb.faults",
    "PA_TIMING": "swarmctl.radio.timing",
    "RadioSettings": "swarmctl.sim.usb.radio",
    "SimDongle": "swarmctl.sim.usb.dongle",
    "SimDongleSpec": "swarmctl.sim.usb.backend",
    "SimUsbBackend": "swarmctl.sim.usb.backend",
    "Transceiver": "swarmctl.sim.usb.radio",
    "Transmission": "swarmctl.sim.usb.radio",
    "UsbFailure": "swarmctl.sim.usb.dongle",
    "datasheet_max_ack_bytes": "swarmctl.radio.timing",
    "device_descriptor": "swarmctl.sim.usb.descriptors",
    "dongle_faults_from_config": "swarmctl.sim.usb.faults",
    "get_descriptor": "swarmctl.sim.usb.descriptors",
    "interface_descriptor": "swarmctl.sim.usb.descriptors",
    "on_air_s": "swarmctl.radio.timing",
    "sim_backend_from_config": "swarmctl.sim.usb.backend",
    "timing_for": "swarmctl.radio.timing",
}


__getattr__ = lazy_exports(__name__, _HOMES)
