"""Drive Bitcraze's cfclient GUI against a simulated Crazyflie and report what works.

cfclient is not a dependency of swarmctl (a Qt GUI with its own pinned cflib), so it is
installed separately, in a throwaway venv together with this checkout::

    python3 -m venv /tmp/cfcvenv
    /tmp/cfcvenv/bin/pip install cfclient -e .
    QT_QPA_PLATFORM=offscreen /tmp/cfcvenv/bin/swarmctl sim exec configs/one-flow.yaml \\
        --no-vrpn -- /tmp/cfcvenv/bin/python tools/cfclient_probe.py --expect-flow-deck

Nothing in the test suite or CI imports this file. It opens cfclient's real main window
(offscreen), connects as a person would (its start-up scan, pick the interface, Connect),
waits for the parameters to be read, then checks what issue #13 listed: no exception, warning or
error dialog anywhere in cfclient; every Value cell of the Parameters tab filled and a Set
round trip through the tab's own widgets; the flight tab's assist modes and command-based
flight buttons (with a positioning deck: Take off, then Land, followed in cfclient's pose
logger); the about box's decks and sensors; each log configuration cfclient ships
started and delivering data; console text and the task dump; every tab shown while
connected. One line per check; the exit status is the number of failed checks.

Modal message boxes would block an offscreen run forever, so ``QMessageBox``'s static
dialogs are replaced by recorders: each one cfclient opens counts as a failure with its text.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable

DEFAULT_URI = "radio://0/80/2M/E7E7E7E7E7"
# A writable gain outside the controller selection; written, read back and restored.
ROUND_TRIP_PARAM = ("pid_attitude", "yaw_kp")


@dataclass
class Recorder:
    """Everything cfclient reported as going wrong while the probe ran."""

    problems: list[str] = field(default_factory=list)
    qt_warnings: list[str] = field(default_factory=list)
    echo: bool = False

    def add(self, text: str) -> None:
        self.problems.append(text)
        if self.echo:  # at once, so the output shows which step it came with
            print(f"problem: {text}", flush=True)


class _ProblemHandler(logging.Handler):
    def __init__(self, recorder: Recorder) -> None:
        super().__init__(logging.WARNING)
        self._recorder = recorder

    def emit(self, record: logging.LogRecord) -> None:
        text = record.getMessage()
        if record.name == "vispy" and record.levelno < logging.ERROR:
            # vispy installs its own Qt message handler and logs Qt's qWarning()s here: Qt's
            # complaints about the offscreen platform and cfclient's cross-thread widget use.
            self._recorder.qt_warnings.append(text)
            return
        if record.exc_info:
            text += " | " + repr(record.exc_info[1])
        self._recorder.add(f"log {record.levelname} {record.name}: {text}")


def _install_recorders(recorder: Recorder) -> None:
    from PyQt6 import QtCore
    from PyQt6.QtWidgets import QMessageBox

    def excepthook(kind: type[BaseException], exc: BaseException, tb: Any) -> None:
        recorder.add(f"exception {kind.__name__}: {exc}")

    def thread_hook(args: threading.ExceptHookArgs) -> None:
        recorder.add(f"exception in thread {args.exc_type.__name__}: {args.exc_value}")

    sys.excepthook = excepthook
    threading.excepthook = thread_hook
    logging.getLogger().addHandler(_ProblemHandler(recorder))

    def qt_messages(kind: Any, _context: Any, message: str) -> None:
        if kind in (QtCore.QtMsgType.QtCriticalMsg, QtCore.QtMsgType.QtFatalMsg):
            recorder.add(f"qt: {message}")

    QtCore.qInstallMessageHandler(qt_messages)

    def dialog(kind: str) -> Callable[..., Any]:
        def record(_parent: Any, title: str, text: str, *_rest: Any) -> Any:
            recorder.add(f"dialog {kind} {title!r}: {text}")
            return QMessageBox.StandardButton.Ok

        return record

    for kind in ("about", "critical", "warning", "information"):
        setattr(QMessageBox, kind, staticmethod(dialog(kind)))


class Probe:
    """One cfclient main window and the checks run against it."""

    def __init__(self, uri: str, timeout: float) -> None:
        from PyQt6.QtWidgets import QApplication

        self.uri = uri
        self.timeout = timeout
        self.recorder = Recorder()
        self.results: list[tuple[str, bool, str]] = []
        self.app = QApplication(sys.argv[:1])
        startup = Recorder()
        _install_recorders(startup)
        from cfclient.ui.main import MainUI

        self.window = MainUI()
        self.window.show()
        self.pump(0.5)
        # What the window says before any Crazyflie is involved is about this machine (no
        # network for the firmware-release check, no OpenGL offscreen): shown, not counted.
        for text in startup.problems + startup.qt_warnings:
            print(f"note (startup, not counted) {text}", flush=True)
        startup.problems = []
        startup.qt_warnings = []
        startup.echo = True
        self.recorder = startup
        # Every tab open, not only the default Flight Control, so that each tab's connect
        # handlers run as they would for a user who opened it.
        for tab in self.window.loaded_tab_toolboxes.values():
            self.window._tab_toolbox_show_as_tab(tab)
        self.cf = self.window.cf
        self.tabs = self.window.loaded_tab_toolboxes

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.app.processEvents()
            time.sleep(0.01)

    def wait(self, condition: Callable[[], bool], timeout: float | None = None) -> bool:
        end = time.monotonic() + (self.timeout if timeout is None else timeout)
        while time.monotonic() < end:
            self.app.processEvents()
            if condition():
                return True
            time.sleep(0.01)
        return condition()

    def check(self, name: str, ok: bool, detail: str = "") -> None:
        self.results.append((name, ok, detail))
        print(f"{'PASS' if ok else 'FAIL'} {name}: {detail}", flush=True)

    def connect(self) -> None:
        window = self.window
        # cfclient scans once by itself at start; Connect is clicked once that scan has listed
        # the vehicle. (A link opened while a scan still sweeps the vehicle's channel stalls:
        # docs/sim.md, "cfclient".)
        combo = window.interfaceCombo
        # cflib's scan leaves the factory address out of the URIs it lists.
        wanted = {self.uri, self.uri.removesuffix("/E7E7E7E7E7")}
        found = self.wait(lambda: any(combo.findText(u) >= 0 for u in wanted))
        items = [combo.itemText(i) for i in range(1, combo.count())]
        self.check("scan lists the URI", found, f"interfaces {items}")
        combo.setCurrentIndex(max(combo.findText(u) for u in wanted))
        started = time.monotonic()
        window.connectButton.click()
        connected = self.wait(lambda: self.cf.is_connected() and self.cf.param.is_updated)
        toc = self.cf.param.toc.toc
        known = sum(len(self.cf.param.values.get(group, {})) for group in toc)
        total = sum(len(names) for names in toc.values())
        self.check(
            "connect completes (TOCs and all parameter values)",
            connected,
            f"{time.monotonic() - started:.1f} s, {known}/{total} values",
        )
        self.pump(2.0)  # the tabs' connect handlers and first log packets

    def parameters_tab(self) -> None:
        from PyQt6.QtCore import QItemSelectionModel, QModelIndex

        tab = self.tabs["Parameters"]
        model = tab._model

        def unfilled() -> list[str]:
            return [
                f"{group.name}.{node.name}"
                for group in model._nodes
                for node in group.children
                if node.value == "" or node.is_updating
            ]

        # The tab asks for every value again when its connect handler runs, after cflib's
        # own first read; the cells fill as that second read comes back.
        started = time.monotonic()
        self.wait(lambda: not unfilled(), 120.0)
        took = time.monotonic() - started
        empty = [
            f"{group.name}.{node.name}"
            for group in model._nodes
            for node in group.children
            if node.value == "" or node.is_updating
        ]
        total = sum(len(group.children) for group in model._nodes)
        self.check(
            "Parameters tab: every Value filled",
            not empty and total > 0,
            f"{total - len(empty)}/{total} filled {took:.1f} s after connect"
            + (f", empty: {empty}" if empty else ""),
        )
        group_name, param_name = ROUND_TRIP_PARAM
        row = next(i for i, g in enumerate(model._nodes) if g.name == group_name)
        group = model._nodes[row]
        child = next(i for i, n in enumerate(group.children) if n.name == param_name)
        node = group.children[child]
        source = model.index(child, 0, model.index(row, 0, QModelIndex()))
        view_index = tab.proxyModel.mapFromSource(source)
        tab.paramTree.selectionModel().select(
            view_index, QItemSelectionModel.SelectionFlag.ClearAndSelect
        )
        self.pump(0.3)
        before = node.value
        target = f"{float(before) * 1.5 + 0.5:.5g}"
        enabled = tab.setParamButton.isEnabled()
        tab.currentValue.setText(target)
        tab.setParamButton.click()
        written = self.wait(lambda: node.value == target, 60.0)  # queued behind the re-read
        self.cf.param.request_param_update(f"{group_name}.{param_name}")
        read_back = self.wait(
            lambda: (
                self.cf.param.get_value(f"{group_name}.{param_name}") == target
                or float(self.cf.param.get_value(f"{group_name}.{param_name}")) == float(target)
            ),
            10.0,
        )
        self.check(
            f"Parameters tab: Set {group_name}.{param_name}",
            enabled and written and read_back,
            f"Set enabled={enabled}, {before} -> {node.value} (asked {target})",
        )
        self.cf.param.set_value(f"{group_name}.{param_name}", before)
        self.wait(lambda: node.value == before, 10.0)

    def flight_tab(self, flow_deck: bool) -> None:
        tab = self.tabs["Flight Control"]
        combo = tab._assist_mode_combo
        items = [combo.itemText(i) for i in range(combo.count())]
        usable = [
            combo.itemText(i) for i in range(combo.count()) if combo.model().item(i).isEnabled()
        ]
        want = {"Height hold", "Hover", "Position hold"} if flow_deck else {"Altitude hold"}
        self.check(
            "flight tab: assist modes",
            combo.isEnabled() and want <= set(usable),
            f"listed {items}, selectable {usable}, current {combo.currentText()!r}",
        )
        buttons = (tab.commanderTakeOffButton, tab.commanderLandButton)
        on = tab.commanderBox.isEnabled() and all(b.isEnabled() for b in buttons)
        tip = tab.commanderBox.toolTip()
        self.check(
            "flight tab: Take off / Land "
            + ("enabled" if flow_deck else "disabled (no positioning deck)"),
            on == flow_deck,
            f"enabled={on}" + (f", tooltip {tip!r}" if tip else ""),
        )
        if on:
            self._take_off_and_land(tab)
        motors = tab.estimateThrust.text()
        self.check("flight tab: motor/thrust log shown", motors != "", f"thrust label {motors!r}")

    def _take_off_and_land(self, tab: Any) -> None:
        """Click Take off, then Land, and follow the height in cfclient's own pose logger."""

        def height() -> float:
            return float(tab._helper.pose_logger.position[2])

        tab.commanderTakeOffButton.click()  # to 0.5 m above where it is, in 1 s
        up = self.wait(lambda: height() > 0.4, 15.0)
        self.pump(2.0)
        hover = height()
        tab.commanderLandButton.click()
        down = self.wait(lambda: height() < 0.05, 15.0)
        self.pump(1.0)
        self.check(
            "flight tab: Take off then Land fly",
            up and down,
            f"height after take-off {hover:.2f} m, after landing {height():.2f} m",
        )

    def about_box(self, flow_deck: bool) -> None:
        about = self.window._about_dialog
        about.show()
        if flow_deck:
            self.wait(lambda: "bcFlow2" in about._decks_text, 10.0)
        else:
            self.pump(2.0)
        about.hide()
        decks = about._decks_text
        self.check(
            "about box: Decks found",
            ("bcFlow2" in decks) == flow_deck,
            repr(decks) if decks else "none (as on a Crazyflie without decks)",
        )
        sensors = about._imu_sensors_text
        self.check("about box: Sensors found", sensors != "", repr(sensors))

    def log_configs(self) -> None:
        configs = self.window.logConfigReader.getLogConfigs()
        refused = []
        for config in configs:
            data: list[float] = []
            errors: list[str] = []
            config.data_received_cb.add_callback(lambda ts, d, c, out=data: out.append(ts))
            config.error_cb.add_callback(lambda c, msg, out=errors: out.append(msg))
            if not config.valid:
                refused.append(f"{config.name}: not valid (unknown variable)")
                continue
            config.start()
            got = self.wait(lambda d=data, e=errors: bool(d or e), 10.0)
            config.delete()
            self.wait(lambda c=config: not c.added, 5.0)
            if errors or not got:
                refused.append(f"{config.name}: {errors or 'no data'}")
        self.check(
            "bundled log configurations accepted and delivering data",
            bool(configs) and not refused,
            f"{len(configs) - len(refused)}/{len(configs)}"
            + (f", refused: {refused}" if refused else ""),
        )

    def console_tab(self) -> None:
        tab = self.tabs["Console"]
        text = tab.console.toPlainText()
        self.check("console tab: text received", text.strip() != "", repr(text[:80]))
        before = len(text)
        enabled = tab._dumpSystemLoadButton.isEnabled()
        tab._dumpSystemLoadButton.click()
        grew = self.wait(lambda: len(tab.console.toPlainText()) > before, 10.0)
        added = tab.console.toPlainText()[before:]
        self.check("console tab: Task dump", enabled and grew, repr(added[:120]))

    def visit_tabs(self) -> None:
        names = []
        for name, tab in self.tabs.items():
            self.window.tab_widget.setCurrentWidget(tab)
            self.pump(0.5)
            names.append(name)
        self.check("every tab shown while connected", bool(names), ", ".join(names))

    def problems(self) -> None:
        seen = self.recorder.problems
        self.check(
            "no exception, warning or error dialog",
            not seen,
            f"{len(seen)}" + "".join(f"\n    {p}" for p in seen),
        )
        for text in sorted(set(self.recorder.qt_warnings)):
            count = self.recorder.qt_warnings.count(text)
            print(f"note (Qt warning, not counted) {count} x {text}", flush=True)

    def close(self) -> None:
        self.cf.close_link()
        self.wait(lambda: not self.cf.is_connected(), 5.0)
        self.window.scanner.quit()
        self.app.closeAllWindows()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--uri", default=DEFAULT_URI)
    parser.add_argument("--expect-flow-deck", action="store_true")
    parser.add_argument("--timeout", type=float, default=60.0, help="connect timeout, s")
    args = parser.parse_args()
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    # A fresh cfclient configuration: no saved URI, tabs or TOC cache from an earlier run.
    os.environ["XDG_CONFIG_HOME"] = tempfile.mkdtemp(prefix="cfclient-probe-")
    logging.basicConfig(level=logging.INFO)
    probe = Probe(args.uri, args.timeout)
    probe.connect()
    if probe.cf.is_connected():
        probe.parameters_tab()
        probe.flight_tab(args.expect_flow_deck)
        probe.about_box(args.expect_flow_deck)
        probe.log_configs()
        probe.console_tab()
        probe.visit_tabs()
    probe.problems()
    probe.close()
    failed = [name for name, ok, _ in probe.results if not ok]
    print(f"{len(probe.results) - len(failed)} passed, {len(failed)} failed", flush=True)
    return len(failed)


if __name__ == "__main__":
    sys.exit(main())
