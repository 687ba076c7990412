"""One test per validation rule: the exact one-line message, key path included."""

from __future__ import annotations

import pytest

from tests.config.build import DELETE, error_of

# (changes to the base config, the exact message)
CASES: dict[str, tuple[dict[str, object], str]] = {
    # --- unknown keys, with and without a close match ---------------------------------------
    "unknown top-level key": (
        {"vehicle": []},
        "t.yaml: vehicle: unknown key (did you mean 'vehicles'?)",
    ),
    "unknown radio key": (
        {"radios[0].arcs": 3},
        "t.yaml: radios[0].arcs: unknown key (did you mean 'arc'?)",
    ),
    "unknown gain key": (
        {"vehicles[1].gains": {"z": {"kpp": 1.0}}},
        "t.yaml: vehicles[1].gains.z.kpp: unknown key (did you mean 'kp'?)",
    ),
    "unknown key without a close match": (
        {"mocap.colour": "red"},
        "t.yaml: mocap.colour: unknown key; expected one of: server, kind, up_axis, axes, "
        "rate_hz, stale_after_s, body_mode",
    ),
    "unknown geofence key": (
        {"flight.geofence": {"mn": [0, 0, 0], "max": [1, 1, 1]}},
        "t.yaml: flight.geofence.mn: unknown key (did you mean 'min'?)",
    ),
    "non-string key": (
        {"mocap": {1: "x", "server": "h"}},
        "t.yaml: mocap: key 1 (an integer) is not a string",
    ),
    # --- wrong types --------------------------------------------------------------------------
    "string where an integer goes": (
        {"radios[0].arc": "3"},
        "t.yaml: radios[0].arc: expected an integer, got '3' (a string); remove the quotes",
    ),
    "bool where an integer goes": (
        {"radios[0].arc": True},
        "t.yaml: radios[0].arc: expected an integer, got true (a boolean)",
    ),
    "float where an integer goes": (
        {"radios[0].power": 2.0},
        "t.yaml: radios[0].power: expected an integer, got 2.0 (a number)",
    ),
    "bool where a number goes": (
        {"mocap.rate_hz": True},
        "t.yaml: mocap.rate_hz: expected a number, got true (a boolean)",
    ),
    "exponent without a dot": (
        {"mocap.rate_hz": "1e2"},
        "t.yaml: mocap.rate_hz: expected a number, got '1e2' (a string); YAML reads an exponent "
        "only with a dot, e.g. 1.0e-3",
    ),
    "infinite number": (
        {"mocap.rate_hz": float("inf")},
        "t.yaml: mocap.rate_hz: expected a finite number, got inf",
    ),
    "text in a vector": (
        {"vehicles[0].start": [0.0, "a", 0.0]},
        "t.yaml: vehicles[0].start[1]: expected a number, got 'a' (a string)",
    ),
    "vector of two": (
        {"vehicles[0].start": [0.0, 0.0]},
        "t.yaml: vehicles[0].start: expected a list of 3 numbers [x, y, z], got 2 items",
    ),
    "number where a string goes": (
        {"vehicles[0].name": 7},
        "t.yaml: vehicles[0].name: expected a string, got 7 (an integer); put it in quotes",
    ),
    "empty string": (
        {"vehicles[0].body": "  "},
        "t.yaml: vehicles[0].body: must not be empty",
    ),
    "mapping where a list goes": (
        {"vehicles": {"cf1": {}}},
        "t.yaml: vehicles: expected a list, got a mapping",
    ),
    "list where a mapping goes": (
        {"mocap": ["tcp://h"]},
        "t.yaml: mocap: expected a mapping, got a list",
    ),
    "gain that is not a number": (
        {"vehicles[0].gains": {"z": {"ki": "high"}}},
        "t.yaml: vehicles[0].gains.z.ki: expected a number, got 'high' (a string)",
    ),
    # --- missing keys -------------------------------------------------------------------------
    "missing vehicles": (
        {"vehicles": DELETE},
        "t.yaml: vehicles: missing required key",
    ),
    "empty vehicles": (
        {"vehicles": []},
        "t.yaml: vehicles: must list at least one entry",
    ),
    "missing uri": (
        {"vehicles[2].uri": DELETE},
        "t.yaml: vehicles[2].uri: missing required key",
    ),
    "missing start": (
        {"vehicles[1].start": DELETE},
        "t.yaml: vehicles[1].start: missing required key",
    ),
    "missing mocap": (
        {"mocap": DELETE},
        "t.yaml: mocap: missing required key",
    ),
    "missing mocap server": (
        {"mocap.server": DELETE, "mocap.rate_hz": 100},
        "t.yaml: mocap.server: missing required key",
    ),
    "radio without index or serial": (
        {"radios[1]": {"arc": 2}},
        "t.yaml: radios[1]: give the dongle an index (0, 1, …) or a serial",
    ),
    # --- radios -------------------------------------------------------------------------------
    "channel out of range": (
        {"vehicles[2].uri": "radio://1/130/2M/E7E7E7E703"},
        "t.yaml: vehicles[2].uri: channel 130 is out of range 0-125",
    ),
    "bad data rate": (
        {"vehicles[0].uri": "radio://0/80/3M/E7E7E7E701"},
        "t.yaml: vehicles[0].uri: data rate '3M' is not one of 250K, 1M, 2M",
    ),
    "address not hexadecimal": (
        {"vehicles[0].uri": "radio://0/80/2M/-E7"},
        "t.yaml: vehicles[0].uri: address '-E7' is not hexadecimal",
    ),
    "power out of range": (
        {"radios[0].power": 4},
        "t.yaml: radios[0].power: 4 is out of range 0-3",
    ),
    "arc out of range": (
        {"radios[1].arc": 16},
        "t.yaml: radios[1].arc: 16 is out of range 0-15",
    ),
    "ard below range": (
        {"radios[0].ard_us": 100},
        "t.yaml: radios[0].ard_us: 100 is out of range 250-4000",
    ),
    "ard not a step of 250": (
        {"radios[0].ard_us": 300},
        "t.yaml: radios[0].ard_us: 300 is not a multiple of 250 µs (crtp.md §1.4)",
    ),
    "ard too short for a full ack": (
        {"radios[0].ard_us": 250},
        "t.yaml: radios[0].ard_us: 250 µs is too short for a 32-byte ack at 2M (cf1); use at "
        "least 500 or leave ard_us out (crtp.md §1.4)",
    ),
    "ard too short at 250K": (
        {"radios[1].ard_us": 1000, "vehicles[2].uri": "radio://1/90/250K/E7E7E7E703"},
        "t.yaml: radios[1].ard_us: 1000 µs is too short for a 32-byte ack at 250K (cf3); use "
        "at least 1500 or leave ard_us out (crtp.md §1.4)",
    ),
    "duplicate radio index": (
        {"radios[1].index": 0},
        "t.yaml: radios[1].index: radio index 0 is already used by radios[0]",
    ),
    "duplicate serial": (
        {"radios": [{"serial": "E7E7E7E7E7"}, {"serial": "E7E7E7E7E7"}]},
        "t.yaml: radios[1].serial: serial E7E7E7E7E7 is already used by radios[0]",
    ),
    "serial a URI would read as an index": (
        {"radios[0].serial": "123"},
        "t.yaml: radios[0].serial: '123' is not a dongle serial (letters and digits, and not a "
        "short number, which a radio URI would read as an index)",
    ),
    "unknown radio kind": (
        {"radios[0].kind": "crazyradoi"},
        "t.yaml: radios[0].kind: 'crazyradoi' is not one of crazyradio (did you mean "
        "'crazyradio'?)",
    ),
    "vehicle on an undeclared radio index": (
        {"vehicles[2].uri": "radio://5/90/2M/E7E7E7E703"},
        "t.yaml: vehicles[2].uri: radio 5 is not declared under radios (declared indices: 0, 1)",
    ),
    "vehicle on an undeclared serial": (
        {"vehicles[2].uri": "radio://E7E7E7E7AA/90/2M/E7E7E7E703", "radios[1].serial": "BEEF"},
        "t.yaml: vehicles[2].uri: radio E7E7E7E7AA is not declared under radios (declared "
        "serials: BEEF)",
    ),
    "vehicle on the index of a radio declared by serial only": (
        {
            "radios": [{"serial": "E7E7E7E7E7"}],
            "vehicles": [{"name": "cf1", "uri": "radio://0/80/2M/E7E7E7E701", "start": [0, 0, 0]}],
        },
        "t.yaml: vehicles[0].uri: radio 0 is not declared under radios (none has an index)",
    ),
    "same channel, rate and address": (
        {"vehicles[1].uri": "radio://0/80/2M/E7E7E7E701"},
        "t.yaml: vehicles[1].uri: channel 80, 2M, address E7E7E7E701 is already used by "
        "vehicles[0] (cf1); two Crazyflies on one channel, rate and address both answer every "
        "packet",
    ),
    "same link across dongles": (
        {"vehicles[2].uri": "radio://1/80/2M/E7E7E7E701"},
        "t.yaml: vehicles[2].uri: channel 80, 2M, address E7E7E7E701 is already used by "
        "vehicles[0] (cf1); two Crazyflies on one channel, rate and address both answer every "
        "packet",
    ),
    "CR2 channel limit": (
        {"sim.dongle_models": {1: "CR2"}, "vehicles[2].uri": "radio://1/110/2M/E7E7E7E703"},
        "t.yaml: vehicles[2].uri: channel 110 is above 100, the highest a Crazyradio 2.0 can "
        "use (sim dongle model CR2, crtp.md §1.5)",
    ),
    "CR2 has no 250K": (
        {"sim.dongle_model": "CR2", "vehicles[0].uri": "radio://0/80/250K/E7E7E7E701"},
        "t.yaml: vehicles[0].uri: a Crazyradio 2.0 has no 250K data rate (sim dongle model CR2)",
    ),
    # --- vehicles -----------------------------------------------------------------------------
    "duplicate vehicle name": (
        {"vehicles[2].name": "cf1"},
        "t.yaml: vehicles[2].name: duplicate vehicle name 'cf1' (also vehicles[0])",
    ),
    "vehicle name unfit for a file name": (
        {"vehicles[0].name": "cf 1"},
        "t.yaml: vehicles[0].name: 'cf 1' may use only letters, digits, '_', '.' and '-' (it "
        "names log files)",
    ),
    "duplicate vehicle body": (
        {"vehicles[1].body": "cf1"},
        "t.yaml: vehicles[1].body: body 'cf1' is already the body of vehicle cf1",
    ),
    "start outside the geofence": (
        {"vehicles[1].start": [4.0, 0.0, 0.0]},
        "t.yaml: vehicles[1].start: [4, 0, 0] is outside flight.geofence (min [-3, -3, -0.1], "
        "max [3, 3, 2.5])",
    ),
    "takeoff point above the geofence": (
        {"vehicles[0].start": [0.0, 0.0, 2.2]},
        "t.yaml: vehicles[0].start: the takeoff point at z 2.7 m (start z + "
        "flight.takeoff_height_m) is above the geofence top 2.5 m",
    ),
    # --- profiles and gains -------------------------------------------------------------------
    "negative gain": (
        {"vehicles[0].gains": {"xy": {"kd": -1}}},
        "t.yaml: vehicles[0].gains.xy.kd: must not be negative, got -1",
    ),
    "unknown profile with a close match": (
        {"control.profiles": {"stiff": {"base": "default"}}, "vehicles[0].gains.profile": "stif"},
        "t.yaml: vehicles[0].gains.profile: unknown profile 'stif' (did you mean 'stiff'?)",
    ),
    "unknown default profile": (
        {"control.profile": "nope"},
        "t.yaml: control.profile: unknown profile 'nope'; known profiles: seed, default",
    ),
    "unknown base profile": (
        {"control.profiles": {"mine": {"base": "sead"}}},
        "t.yaml: control.profiles.mine.base: unknown profile 'sead' (did you mean 'seed'?)",
    ),
    "profile without a base": (
        {"control.profiles": {"mine": {"z": {"kp": 1.0}}}},
        "t.yaml: control.profiles.mine.base: missing required key",
    ),
    "profiles deriving in a loop": (
        {"control.profiles": {"a": {"base": "b"}, "b": {"base": "a"}}},
        "t.yaml: control.profiles.b.base: profiles derive from each other in a loop: a -> b -> a",
    ),
    "profile shadowing a built-in": (
        {"control.profiles": {"seed": {"base": "default"}}},
        "t.yaml: control.profiles.seed: 'seed' is a built-in profile; give yours another name "
        "and base: seed",
    ),
    "hover thrust out of range": (
        {"vehicles[0].gains": {"hover_thrust": 65000}},
        "t.yaml: vehicles[0].gains.hover_thrust: 65000 is out of range 1000-60000",
    ),
    "derivative filter above Nyquist in a profile": (
        {"control.profiles": {"fast": {"base": "default", "z": {"d_filter_hz": 60}}}},
        "t.yaml: control.profiles.fast: z.d_filter_hz 60 Hz must be below 50 Hz, half of "
        "mocap.rate_hz 100 (Nyquist)",
    ),
    "derivative filter above Nyquist for a slow mocap": (
        {"mocap.rate_hz": 15},
        "t.yaml: vehicles[0].gains: xy.d_filter_hz 10 Hz must be below 7.5 Hz, half of "
        "mocap.rate_hz 15 (Nyquist)",
    ),
    # --- mocap --------------------------------------------------------------------------------
    "unsupported server scheme": (
        {"mocap.server": "http://10.0.0.1:3883"},
        "t.yaml: mocap.server: scheme http:// is not supported; write tcp://host:port (TCP "
        "only) or host:port (UDP lob, then TCP)",
    ),
    "server port out of range": (
        {"mocap.server": "tcp://10.0.0.1:70000"},
        "t.yaml: mocap.server: port 70000 is out of range 1-65535",
    ),
    "server port not a number": (
        {"mocap.server": "10.0.0.1:vrpn"},
        "t.yaml: mocap.server: port 'vrpn' is not a number",
    ),
    "server with a path": (
        {"mocap.server": "tcp://10.0.0.1:3883/x"},
        "t.yaml: mocap.server: 'tcp://10.0.0.1:3883/x' has a path; write host or host:port",
    ),
    "server IPv4 out of range": (
        {"mocap.server": "300.1.1.1"},
        "t.yaml: mocap.server: host '300.1.1.1' is not a valid IPv4 address",
    ),
    "server IPv6": (
        {"mocap.server": "tcp://[::1]"},
        "t.yaml: mocap.server: 'tcp://[::1]' looks like an IPv6 address; VRPN is IPv4 only "
        "(vrpn.md §1)",
    ),
    "server host name with a bad character": (
        {"mocap.server": "mo_cap.lab:3883"},
        "t.yaml: mocap.server: host 'mo_cap.lab' is not an IPv4 address or a host name (VRPN is "
        "IPv4 only, vrpn.md §1)",
    ),
    "server without a host": (
        {"mocap.server": "tcp://:3883"},
        "t.yaml: mocap.server: 'tcp://:3883' has no host",
    ),
    "tracker prefix in trackers mode": (
        {"mocap.server": "Tracker0@tcp://10.0.0.1"},
        "t.yaml: mocap.server: the Tracker0@ prefix names one tracker, which only body_mode: "
        "sensors uses; with body_mode: trackers every body is its own tracker",
    ),
    "empty tracker prefix": (
        {"mocap.server": "@10.0.0.1"},
        "t.yaml: mocap.server: tracker name '' before '@' is empty or has spaces",
    ),
    "unknown body mode": (
        {"mocap.body_mode": "sensor"},
        "t.yaml: mocap.body_mode: 'sensor' is not one of trackers, sensors (did you mean "
        "'sensors'?)",
    ),
    "sensor body not tracker:sensor": (
        {"mocap.body_mode": "sensors"},
        "t.yaml: vehicles[0].body: 'cf1' is not <tracker>:<sensor>; body_mode: sensors names "
        "bodies like Tracker0:2",
    ),
    "sensor bodies on two trackers": (
        {
            "mocap.body_mode": "sensors",
            "vehicles[0].body": "T0:0",
            "vehicles[1].body": "T0:1",
            "vehicles[2].body": "T1:0",
        },
        "t.yaml: vehicles[2].body: 'T1:0' is on tracker T1, but vehicles[0].body reads tracker "
        "T0; body_mode: sensors reads one tracker",
    ),
    "sensor body on another tracker than the server names": (
        {
            "mocap.body_mode": "sensors",
            "mocap.server": "T0@tcp://h",
            "vehicles[0].body": "T1:0",
        },
        "t.yaml: vehicles[0].body: 'T1:0' is on tracker T1, but mocap.server reads tracker T0; "
        "body_mode: sensors reads one tracker",
    ),
    "rate not positive": (
        {"mocap.rate_hz": 0},
        "t.yaml: mocap.rate_hz: must be positive, got 0",
    ),
    "stale shorter than a frame": (
        {"mocap.stale_after_s": 0.005},
        "t.yaml: mocap.stale_after_s: 0.005 s is shorter than one frame at rate_hz 100 (0.01 s), "
        "so every pose would count as stale",
    ),
    "axes that mirror the world": (
        {"mocap.axes": ["x", "z", "y"]},
        "t.yaml: mocap.axes: [x, z, y] mirrors the world (left-handed); negate one axis, e.g. "
        "[x, z, -y]",
    ),
    "axes using one letter twice": (
        {"mocap.axes": ["x", "x", "z"]},
        "t.yaml: mocap.axes: [x, x, z] must use each of x, y and z once",
    ),
    "axis that is not an axis": (
        {"mocap.axes": ["x", "w", "z"]},
        "t.yaml: mocap.axes[1]: 'w' is not one of x, y, z, -x, -y, -z",
    ),
    "axes disagreeing with up_axis": (
        {"mocap.axes": ["x", "y", "z"], "mocap.up_axis": "y"},
        "t.yaml: mocap.axes: world z comes from mocap z, but up_axis says y",
    ),
    "unknown up axis": (
        {"mocap.up_axis": "w"},
        "t.yaml: mocap.up_axis: 'w' is not one of z, y, x",
    ),
    # --- flight -------------------------------------------------------------------------------
    "geofence min not below max": (
        {"flight.geofence": {"min": [-1, -1, 0], "max": [1, -1, 2]}},
        "t.yaml: flight.geofence: min y -1 must be below max y -1",
    ),
    "cutoff above takeoff height": (
        {"flight.cutoff_height_m": 0.6},
        "t.yaml: flight.cutoff_height_m: 0.6 m must be below takeoff_height_m 0.5 m",
    ),
    "mocap hold after land": (
        {"flight.mocap_hold_after_s": 2.0},
        "t.yaml: flight.mocap_hold_after_s: 2 s must be below mocap_land_after_s 1 s",
    ),
    "battery threshold out of range": (
        {"flight.low_battery_v": 5},
        "t.yaml: flight.low_battery_v: 5 V is out of range 3.0-4.2 (one LiPo cell)",
    ),
    "link lost after zero packets": (
        {"flight.link_lost_after": 0},
        "t.yaml: flight.link_lost_after: 0 is out of range 1-10000",
    ),
    "negative landing speed": (
        {"flight.landing_speed_mps": -0.3},
        "t.yaml: flight.landing_speed_mps: must be positive, got -0.3",
    ),
    "gesture thresholds reversed": (
        {"flight.gesture": {"body": "hand", "takeoff_above_m": 0.3}, "sim.bodies": []},
        "t.yaml: flight.gesture.land_below_m: 0.4 m must be below takeoff_above_m 0.3 m",
    ),
    "gesture tilt above 90": (
        {"flight.gesture": {"body": "hand", "tilt_threshold_deg": 120}},
        "t.yaml: flight.gesture.tilt_threshold_deg: 120° is more than 90°",
    ),
    "gesture body not simulated": (
        {"flight.gesture": {"body": "hand"}},
        "t.yaml: flight.gesture.body: 'hand' is not listed in sim.bodies; add {name: hand, "
        "position: [x, y, z]} there so --sim can stream it (real flights ignore sim.bodies)",
    ),
    "gesture body is a vehicle": (
        {"flight.gesture": {"body": "cf2"}},
        "t.yaml: flight.gesture.body: 'cf2' is the body of vehicle cf2; the gesture leader must "
        "be a separate rigid body, such as a hand",
    ),
    "logging directory empty": (
        {"logging.directory": ""},
        "t.yaml: logging.directory: must not be empty",
    ),
    # --- sim ----------------------------------------------------------------------------------
    "sim body is a vehicle body": (
        {"sim.bodies": [{"name": "cf3", "position": [0, 0, 1]}]},
        "t.yaml: sim.bodies[0].name: 'cf3' is the body of vehicle cf3; a sim body is a "
        "separate rigid body (e.g. a hand)",
    ),
    "sim body twice": (
        {
            "sim.bodies": [
                {"name": "h", "position": [0, 0, 1]},
                {"name": "h", "position": [0, 0, 2]},
            ]
        },
        "t.yaml: sim.bodies[1].name: 'h' is listed twice (also sim.bodies[0].name)",
    ),
    "sim body without position": (
        {"sim.bodies": [{"name": "h"}]},
        "t.yaml: sim.bodies[0].position: missing required key",
    ),
    "sim seed negative": (
        {"sim.seed": -1},
        "t.yaml: sim.seed: -1 is out of range 0-4294967295",
    ),
    "sim dongle model unknown": (
        {"sim.dongle_model": "CR3"},
        "t.yaml: sim.dongle_model: 'CR3' is not one of PA, CR2 (did you mean 'CR2'?)",
    ),
    "sim dongle model for an undeclared radio": (
        {"sim.dongle_models": {4: "CR2"}},
        "t.yaml: sim.dongle_models.4: radio 4 is not declared under radios",
    ),
    "sim dongle model per radio unknown": (
        {"sim.dongle_models": {1: "XL"}},
        "t.yaml: sim.dongle_models.1: 'XL' is not one of PA, CR2",
    ),
    "sim vrpn port out of range": (
        {"sim.vrpn_port": 70000},
        "t.yaml: sim.vrpn_port: 70000 is out of range 0-65535",
    ),
    "sim noise negative": (
        {"sim.mocap_noise_m": -0.001},
        "t.yaml: sim.mocap_noise_m: must not be negative, got -0.001",
    ),
    "sim vehicle parameter not a number": (
        {"sim.vehicle": {"mass_kg": "light"}},
        "t.yaml: sim.vehicle.mass_kg: expected a number, got 'light' (a string)",
    ),
    # --- faults -------------------------------------------------------------------------------
    "fault without kind": (
        {"sim.faults": [{"vehicle": "cf1"}]},
        "t.yaml: sim.faults[0].kind: missing required key",
    ),
    "unknown fault kind": (
        {"sim.faults": [{"kind": "uplink_los", "vehicle": "cf1", "percent": 5}]},
        "t.yaml: sim.faults[0].kind: unknown fault kind 'uplink_los' (did you mean 'uplink_loss'?)",
    ),
    "fault without its vehicle": (
        {"sim.faults": [{"kind": "silent"}]},
        "t.yaml: sim.faults[0].vehicle: missing required key",
    ),
    "fault on an unknown vehicle": (
        {"sim.faults": [{"kind": "reboot", "vehicle": "cf1x", "at_s": 3}]},
        "t.yaml: sim.faults[0].vehicle: unknown vehicle 'cf1x' (did you mean 'cf1'?)",
    ),
    "fault on an undeclared radio": (
        {"sim.faults": [{"kind": "unplug", "radio": 3, "at_s": 3}]},
        "t.yaml: sim.faults[0].radio: radio 3 is not declared under radios",
    ),
    "fault on an unknown body": (
        {"sim.faults": [{"kind": "mocap_dropout", "body": "hand", "duration_s": 1}]},
        "t.yaml: sim.faults[0].body: unknown body 'hand'",
    ),
    "fault percent out of range": (
        {"sim.faults": [{"kind": "uplink_loss", "vehicle": "cf1", "percent": 150}]},
        "t.yaml: sim.faults[0].percent: 150 % is out of range 0-100",
    ),
    "fault without its parameter": (
        {"sim.faults": [{"kind": "burst_loss", "vehicle": "cf1", "at_s": 2}]},
        "t.yaml: sim.faults[0].duration_s: missing required key",
    ),
    "fault with another kind's parameter": (
        {"sim.faults": [{"kind": "burst_loss", "vehicle": "cf1", "duration_s": 1, "percent": 5}]},
        "t.yaml: sim.faults[0].percent: unknown key; expected one of: kind, vehicle, at_s, "
        "duration_s",
    ),
    "fault with a target its kind has none of": (
        {"sim.faults": [{"kind": "mocap_server_stop", "vehicle": "cf1", "duration_s": 1}]},
        "t.yaml: sim.faults[0].vehicle: unknown key; expected one of: kind, at_s, duration_s",
    ),
    "same_address with itself": (
        {"sim.faults": [{"kind": "same_address", "vehicle": "cf1", "other": "cf1"}]},
        "t.yaml: sim.faults[0].other: 'cf1' is the faulty vehicle itself; name a second vehicle",
    ),
    "same_address with an unknown vehicle": (
        {"sim.faults": [{"kind": "same_address", "vehicle": "cf1", "other": "cf22"}]},
        "t.yaml: sim.faults[0].other: unknown vehicle 'cf22' (did you mean 'cf2'?)",
    ),
    "motor out of range": (
        {"sim.faults": [{"kind": "motor_failure", "vehicle": "cf1", "motor": 5}]},
        "t.yaml: sim.faults[0].motor: 5 is out of range 1-4",
    ),
    "weak battery out of range": (
        {"sim.faults": [{"kind": "weak_battery", "vehicle": "cf1", "voltage_v": 1.5}]},
        "t.yaml: sim.faults[0].voltage_v: 1.5 V is out of range 2-4.2",
    ),
    "negative fault time": (
        {"sim.faults": [{"kind": "reboot", "vehicle": "cf1", "at_s": -1}]},
        "t.yaml: sim.faults[0].at_s: must not be negative, got -1",
    ),
    "latency not positive": (
        {"sim.faults": [{"kind": "latency", "vehicle": "cf1", "ms": 0}]},
        "t.yaml: sim.faults[0].ms: must be positive, got 0",
    ),
    "reboot_after_onboard not a boolean": (
        {"flight.reboot_after_onboard": "yes"},
        "t.yaml: flight.reboot_after_onboard: expected true or false, got 'yes' (a string)",
    ),
    "reboot_after_onboard a number": (
        {"flight.reboot_after_onboard": 1},
        "t.yaml: flight.reboot_after_onboard: expected true or false, got 1 (an integer)",
    ),
    "wind force not a vector": (
        {"sim.faults": [{"kind": "wind", "force_n": 0.01}]},
        "t.yaml: sim.faults[0].force_n: expected a list, got 0.01 (a number)",
    ),
}


@pytest.mark.parametrize(("changes", "message"), CASES.values(), ids=CASES.keys())
def test_rule_reports_one_line_with_key_path(changes: dict[str, object], message: str) -> None:
    assert error_of(changes) == message
