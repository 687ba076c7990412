"""Snapshots shared by the UI tests: a busy swarm, a swarm still connecting, one quitting."""

from __future__ import annotations

from swarmctl.model import Alert, LoopTiming, SwarmSnapshot, VehicleSnapshot

HOVERING = VehicleSnapshot(
    "cf1",
    "HOVER",
    "ready",
    position=(-0.4751, 0.3402, 0.7498),
    yaw_deg=1.5,
    setpoint=(-0.475, 0.34, 0.75),
    sp_yaw_deg=0.0,
    error_m=0.0004,
    thrust_cmd=38210,
    vbat_v=3.92,
    ack_rate=0.995,
    latency_p95_ms=1.24,
    mocap_age_ms=6.0,
    mocap_rate_hz=100.0,
)
WEAK = VehicleSnapshot(
    "cf2",
    "HOVER",
    "ready",
    position=(0.5, 0.5, 0.5),
    setpoint=(0.5, 0.5, 0.5),
    error_m=0.012,
    thrust_cmd=39000,
    vbat_v=3.05,
    ack_rate=0.72,
    latency_p95_ms=3.5,
    mocap_age_ms=250.0,
    mocap_rate_hz=40.0,
)
CONNECTING = VehicleSnapshot("cf3", "GROUNDED", "connecting", progress="TOC 40/112")
LOST = VehicleSnapshot(
    "cf4-long-name",
    "LANDING",
    "lost",
    position=(1.0, -1.0, 0.2),
    setpoint=(1.0, -1.0, 0.0),
    error_m=0.2,
    thrust_cmd=30000,
    vbat_v=3.7,
    ack_rate=0.0,
    mocap_age_ms=12.0,
    mocap_rate_hz=99.0,
)

BUSY = SwarmSnapshot(
    t_s=42.25,
    vehicles=(HOVERING, WEAK, CONNECTING, LOST),
    alerts=(
        Alert(10.0, "info", "all vehicles connected"),
        Alert(40.5, "warning", "battery low 3.05 V", "cf2"),
        Alert(41.0, "error", "link lost", "cf4-long-name"),
    ),
    timing=LoopTiming(
        ticks=4225,
        period_mean_ms=10.02,
        period_p99_ms=13.4,
        compute_mean_us=850,
        compute_p99_us=2100,
        late_ticks=3,
    ),
    selected="cf2",
)

STARTING = SwarmSnapshot(
    t_s=0.8,
    vehicles=(
        VehicleSnapshot("cf1", "GROUNDED", "connecting", progress="TOC 40/112"),
        VehicleSnapshot("cf2", "GROUNDED", "connecting", progress="yaw sync"),
        VehicleSnapshot("cf3", "GROUNDED", "connecting"),
    ),
)

QUITTING = SwarmSnapshot(
    t_s=95.0,
    vehicles=(
        VehicleSnapshot(
            "cf1",
            "LANDING",
            "ready",
            position=(0.0, 0.0, 0.12),
            setpoint=(0.0, 0.0, 0.1),
            error_m=0.02,
            thrust_cmd=33000,
            vbat_v=3.6,
            ack_rate=1.0,
            latency_p95_ms=0.9,
            mocap_age_ms=4.0,
            mocap_rate_hz=100.0,
        ),
        VehicleSnapshot("cf2", "GROUNDED", "ready", vbat_v=3.8, ack_rate=1.0, mocap_age_ms=5.0),
    ),
    alerts=tuple(Alert(80.0 + i, "info", f"note {i}") for i in range(8)),
    timing=LoopTiming(ticks=9500, period_mean_ms=10.0, period_p99_ms=11.2, compute_mean_us=400),
    follow=True,
    quitting=True,
)
