"""Terminal views: the only importers of ``rich`` and ``prompt_toolkit`` (design.md lesson 13).

Views are pure functions from data to rich renderables; nothing here touches radios, mocap or
the simulator.
"""

from swarmctl.ui.app import LiveView, run_ui
from swarmctl.ui.config_view import BudgetRow, config_summary, print_config_summary
from swarmctl.ui.headless import HeadlessLog, format_status, run_headless
from swarmctl.ui.mocap_view import BodyRow, MocapLive, PoseRow, mocap_table, print_mocap_table
from swarmctl.ui.report_view import (
    expectation_table,
    print_expectations,
    print_report,
    print_tracking,
    report_table,
    tracking_table,
)
from swarmctl.ui.scan_view import DongleRow, FoundRow, ScanProgressBar, print_scan, scan_view
from swarmctl.ui.swarm_summary import SwarmLayout
from swarmctl.ui.views import SnapshotSource, ViewThresholds, swarm_view, vehicle_table

__all__ = [
    "BodyRow",
    "BudgetRow",
    "DongleRow",
    "FoundRow",
    "HeadlessLog",
    "LiveView",
    "MocapLive",
    "PoseRow",
    "ScanProgressBar",
    "SnapshotSource",
    "SwarmLayout",
    "ViewThresholds",
    "config_summary",
    "expectation_table",
    "format_status",
    "mocap_table",
    "print_config_summary",
    "print_expectations",
    "print_mocap_table",
    "print_report",
    "print_scan",
    "print_tracking",
    "report_table",
    "run_headless",
    "run_ui",
    "scan_view",
    "swarm_view",
    "tracking_table",
    "vehicle_table",
]
