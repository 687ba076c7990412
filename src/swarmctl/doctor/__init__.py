"""``swarmctl doctor``: go / no-go checks before anyone arms a vehicle.

The probe (``doctor.probe``, the IO shell) measures the USB bus, the mocap stream and every
vehicle into plain records (``doctor.measurements``); the checks (``doctor.checks``,
``doctor.mocap_checks``, ``doctor.vehicle_checks``) turn those records and the configuration
into ✔ / ⚠ / ✘ lines and the verdict (``doctor.results``), and ``doctor.report`` renders them.
Everything but the probe is pure.
"""

from swarmctl.doctor.checks import run_checks
from swarmctl.doctor.measurements import Measurements
from swarmctl.doctor.report import report_lines, report_object
from swarmctl.doctor.results import Check, Section, Status, verdict

__all__ = [
    "Check",
    "Measurements",
    "Section",
    "Status",
    "report_lines",
    "report_object",
    "run_checks",
    "verdict",
]
