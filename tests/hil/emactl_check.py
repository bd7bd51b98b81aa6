#!/usr/bin/python3
"""Judges the emactl host-in-the-loop cases (tests/hil/emactl_test.sh) from their outputs.

Usage: emactl_check.py OUT_DIR CONFIG.toml

Every figure is derived here from the configuration, the bench truths and the physics, and every capture
is decoded here from the protocol's layout (docs/can-protocol.md), not with the project's codec.
Exit status 0 when every check passed, 1 otherwise.
"""
import json
import math
import os
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
failures = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        failures.append(what)


def load_config(path):
    """A configuration with its include chain, key by key (firmware/config/config_reader.hpp)."""
    with open(path, "rb") as f:
        t = tomllib.load(f)
    inc = t.pop("include", None)
    if inc is None:
        return t
    base = load_config(os.path.join(os.path.dirname(path), inc))
    for k, v in t.items():
        if isinstance(v, dict) and isinstance(base.get(k), dict):
            base[k] = merge(base[k], v)
        else:
            base[k] = v
    return base


def merge(a, b):
    out = dict(a)
    for k, v in b.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def read(out, name, ext):
    with open(os.path.join(out, name + "." + ext)) as f:
        return f.read()


def result(out, name):
    rc = int(read(out, name, "rc").strip())
    text = read(out, name, "json")
    return rc, (json.loads(text) if text.strip() else None)


def frames(out, name):
    """(t_s, id, bytes) of every line of a candump -L capture."""
    rows = []
    for line in read(out, name, "dump").splitlines():
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            continue
        ident, data = parts[2].split("#", 1)
        if data.startswith("#"):
            data = data[2:]  # FD: flags nibble
        rows.append((float(parts[0].strip("()")), int(ident, 16), bytes.fromhex(data)))
    return rows


SCALE_A = 0.01  # [A/count] the configured current scale (config/hil_commissioning_3d.toml default)


def setpoint_currents(data):
    """[A] the four 12-bit signed slots of a classic setpoint frame (bits 0..47, little-endian)."""
    v = int.from_bytes(data[:8], "little")
    out = []
    for k in range(4):
        c = (v >> (12 * k)) & 0xFFF
        out.append((c - 0x1000 if c & 0x800 else c) * SCALE_A)
    return out


def is_setpoint(ident):
    return 0x201 <= ident <= 0x204


def judge_scan(out):
    rc, j = result(out, "scan_faults")
    check(rc == 1, f"scan_faults: exit status {rc}, expected 1 (a failed check)")
    kinds = {(f["kind"], f["node_id"]) for f in j["findings"]}
    check(("missing", 4) in kinds, "scan_faults: names node 4 missing")
    check(("duplicate", 2) in kinds, "scan_faults: names node 2 answered by two nodes")
    check(kinds <= {("missing", 4), ("duplicate", 2)}, f"scan_faults: no other finding ({sorted(kinds)})")
    ids = sorted(n["node_id"] for n in j["nodes"])
    check(ids == [1, 2, 3, 5, 6, 7, 8], f"scan_faults: lists exactly the emulated nodes ({ids})")
    rc, j = result(out, "scan_ok")
    check(rc == 0 and j["pass"] and not j["findings"], f"scan_ok: passes (exit {rc}, findings {j['findings']})")
    check(sorted(n["node_id"] for n in j["nodes"]) == list(range(1, 9)), "scan_ok: lists nodes 1..8")
    # Nothing was sent by a scan without --start.
    for name in ("scan_faults", "scan_ok"):
        sent = [f for f in frames(out, name) if f[1] == 0 or f[1] == 0x80 or is_setpoint(f[1]) or f[1] == 0x77F]
        check(not sent, f"{name}: no NMT, SYNC, setpoint or controller heartbeat on the bus ({len(sent)})")


def judge_wiring(out, cfg):
    rc, j = result(out, "wiring_faults")
    check(rc == 1, f"wiring_faults: exit status {rc}, expected 1")
    v = {c["coil"]: c for c in j["coils"]}
    expect = {0: ("swapped", 1), 1: ("swapped", 0), 3: ("inverted", -1), 5: ("dead", -1)}
    for coil in range(8):
        want, other = expect.get(coil, ("ok", -1))
        got = v[coil]["verdict"]
        ok = got == want and (want != "swapped" or v[coil]["swapped_with"] == other)
        check(ok, f"wiring_faults: coil {coil} {got} (swapped with {v[coil]['swapped_with']}), expected {want}")
    rc, j = result(out, "wiring_ok")
    check(rc == 0 and j["pass"], f"wiring_ok: a bench wired as configured passes (exit {rc})")
    # Step response of a 5 Hz first-order current loop, tau = 1 / (2 pi 5 Hz): x(t) = 1 - exp(-t / tau),
    # t(x) = -tau ln(1 - x). The step is 0.25 A = 25 counts; a reading is within half a count (0.02 of
    # the step) of the true current, so the 10 % crossing lies between t(0.08) and t(0.12) and the 90 %
    # one between t(0.88) and t(0.92), each interpolated between samples at most `resolution_s` apart,
    # and the bench applies a setpoint at its next 1 ms tick.
    tau = 1.0 / (2 * math.pi * 5.0)
    t = lambda x: -tau * math.log(1 - x)
    for c in j["coils"]:
        s = c["step"]
        slack = 2 * s["resolution_s"] + 2e-3
        lo, hi = t(0.88) - t(0.12) - slack, t(0.92) - t(0.08) + slack
        r = s["rise_time_s"]
        check(r is not None and lo <= r <= hi,
              f"wiring_ok: coil {c['coil']} rise time {r} s within [{lo:.4f}, {hi:.4f}] (tau ln 9 = {tau * math.log(9):.4f} s)")
        # Settled to within one count of 0.5 A (0.5 s is 15.7 tau), no overshoot beyond one count of the step.
        check(abs(s["steady_error_a"]) <= SCALE_A and s["overshoot"] <= SCALE_A / 0.25 + 1e-9,
              f"wiring_ok: coil {c['coil']} steady error {s['steady_error_a']} A, overshoot {s['overshoot']}")
        # Heating 20 degC/A^2, time constant 0.5 s: 0.3 s at 0.25 A (towards 1.25 degC) gives
        # 1.25 (1 - e^-0.6) = 0.56 degC, then 0.5 s at 0.5 A (towards 5 degC) 5 - 4.44 e^-1 = 3.37 degC
        # at least (a stalled host only lengthens the holds), never beyond the steady 5 degC; the status
        # reports whole degrees, so 3.37 may read as 3 (or 2 after the rounding of the starting 35 degC).
        check(2 <= c["temperature_rise_c"] <= 5, f"wiring_ok: coil {c['coil']} temperature rise {c['temperature_rise_c']} degC in [2, 5]")


def judge_sigint(out, name="sigint"):
    rc, j = result(out, name)
    check(rc == 8, f"{name}: exit status {rc}, expected 8 (interrupted)")
    # Counted from the instant kill() had returned (the signal pending); the shell's time before it only
    # shows how long it was descheduled around the call.
    t_before, t_kill = (float(x) for x in read(out, name, "t").split())
    print(f"      {name}: kill() took {1e3 * (t_kill - t_before):.2f} ms of the shell's time")
    fr = frames(out, name)
    before = [f for f in fr if is_setpoint(f[1]) and f[0] < t_kill]
    flowing = any(abs(setpoint_currents(f[2])[2]) > 0.3 for f in before if f[1] == 0x201)
    check(flowing, f"{name}: coil 2 was commanded its 0.4 A before the signal")
    after = [f for f in fr if f[0] >= t_kill]
    # Coil 2 is slot 2 of group 1 (0x201); group 2 (0x202) carries zero throughout. A cycle is G1, G2,
    # SYNC: the first zero cycle starts at the first all-zero 0x201 frame.
    first_zero = next((i for i, f in enumerate(after) if f[1] == 0x201 and not any(setpoint_currents(f[2]))), None)
    check(first_zero is not None, f"{name}: a zero setpoint follows the signal")
    if first_zero is None:
        return
    syncs = sum(1 for f in after[:first_zero] if f[1] == 0x080)
    check(syncs <= 2, f"{name}: {syncs} SYNC cycle(s) between the signal and the first zero setpoint, at most 2")
    later = [f for f in after[first_zero:] if is_setpoint(f[1])]
    check(all(not any(setpoint_currents(f[2])) for f in later), f"{name}: every later setpoint is zero ({len(later)} frames)")
    t_zero = after[first_zero][0]
    stops = {f[2][1] for f in after if f[1] == 0x000 and f[2][0] == 0x02 and f[0] >= t_zero}
    check(stops >= set(range(1, 9)), f"{name}: NMT stop to nodes 1..8 after the zero setpoints ({sorted(stops)})")


def judge_monitor(out):
    rc, j = result(out, "monitor")
    check(rc == 0 and j is not None, f"monitor: exit status {rc}")
    # Beside a coil-test of 8 coils: two classic setpoint frames per SYNC, and the coil-test's heartbeat.
    check(j["sync_per_s"] > 0 and abs(j["setpoints_per_s"] - 2 * j["sync_per_s"]) <= 2 / j["window_s"] + 1e-9,
          f"monitor: {j['setpoints_per_s']:.1f} setpoint frames/s for {j['sync_per_s']:.1f} SYNC/s (two per cycle)")
    check(j["controller_heartbeats"] > 0, f"monitor: sees the controller heartbeat ({j['controller_heartbeats']})")
    # Worst-case stuffed classic frames of 1..8 bytes take 65..135 bits (docs/can-protocol.md) at 1 Mbit/s.
    f = j["frames_per_s"]
    check(f * 65e-6 - 1e-9 <= j["bus_load"] <= f * 135e-6 + 1e-9,
          f"monitor: bus load {j['bus_load']:.4f} within {f:.0f} frames/s x [65, 135] us")
    check(j["error_frames"] == 0 and all(n["e2e_wrong_crc"] == 0 for n in j["nodes"]), "monitor: no error frame, no E2E failure")


def judge_refusals(out):
    rc, j = result(out, "no_arm")
    check(rc == 2, f"no_arm: exit status {rc}, expected 2 (usage: --arm missing)")
    check("--arm" in read(out, "no_arm", "err"), "no_arm: the message asks for --arm")
    rc, j = result(out, "other_controller")
    check(rc == 5, f"other_controller: exit status {rc}, expected 5 (safety)")
    check(j is not None and "another controller" in j["refused"], f"other_controller: refusal names it ({j and j['refused']})")
    for name in ("no_arm", "other_controller"):
        sent = [f for f in frames(out, name) if is_setpoint(f[1]) or f[1] == 0x080]
        check(not sent, f"{name}: no setpoint or SYNC on the bus ({len(sent)} frames)")


def judge_coil_limit(out):
    # Every coil's own current_limit_a is 0.3 A in the configuration emactl read, below the 0.5 A
    # commissioning limit and the 0.5 A asked: the request is reduced to 0.3 A, never refused or exceeded.
    rc, j = result(out, "coil_limit")
    sp = [abs(x) for f in frames(out, "coil_limit") if is_setpoint(f[1]) for x in setpoint_currents(f[2])]
    worst = max(sp, default=0.0)
    check(sp and 0.25 <= worst <= 0.3 + 1e-9,
          f"coil_limit: largest setpoint {worst:.2f} A for 0.5 A asked, coil limit 0.3 A (exit status {rc})")


def judge_limit(out, names):
    # The commissioning limit: 0.5 A by default, below every coil's current_limit_a (5 A) here.
    worst = 0.0
    for name in names:
        for f in frames(out, name):
            if is_setpoint(f[1]):
                worst = max(worst, max(abs(x) for x in setpoint_currents(f[2])))
    check(worst <= 0.5 + 1e-9, f"every setpoint of every capture within the 0.5 A commissioning limit (largest {worst:.2f} A)")


def plant(cfg):
    p = cfg["plant"]
    R, rf, eta, rr, M = p["radius_m"], p["fluid_density_kg_m3"], p["viscosity_pa_s"], p["robot_density_kg_m3"], p["magnetization_a_m"]
    return dict(a1=-9 * eta / (2 * R * R * rr), a2=-0.15 * rf / (R * rr), a3=-2.25 * rf / (R * rr),
                a4=math.sqrt(2 * R * rf / eta), a5=M / rr)


def drag_slope(c, s):
    """d(drag)/dv of the plant model at speed s, by a central difference of the drag itself."""
    drag = lambda w: c["a1"] * w + c["a2"] * abs(w) * w + c["a3"] * abs(w) * w / (1 + c["a4"] * math.sqrt(abs(w)))
    h = 1e-6
    return (drag(s + h) - drag(s - h)) / (2 * h)


def judge_calibrate(out, cfg):
    rc, j = result(out, "calibrate")
    check(rc == 0 and j["pass"], f"calibrate: exit status {rc}, refusals {j and j.get('refusals')}")
    true_rows = None
    for line in read(out, "calibrate", "bench.out").splitlines():
        if "true actuation" in line:
            true_rows = [[float(x) for x in r.split()] for r in line.split("rows", 1)[1].split(";")]
    check(true_rows is not None and len(true_rows) == 3 and all(len(r) == 8 for r in true_rows),
          "calibrate: the bench printed its 3 x 8 true matrix")
    if not true_rows or not j.get("actuation_tpm_per_a"):
        return
    # The tolerance from the tracker noise and the excitation. Each pattern's velocity is the slope of
    # N positions dt apart with noise sigma_p: var(v) = sigma_p^2 / sum (t - tbar)^2 = 12 sigma_p^2 /
    # (dt^2 N (N^2 - 1)); N is at least hold x rate - 1 (a frame may straddle the window). The gradient
    # is -drag(v) / a5, so sigma_u = |drag'(v)| / a5 sigma_v, taken at the fastest the patterns may
    # drive the robot: the gradient share (0.5) of the cap over the Stokes term, v = a5 g / |a1|. The 16
    # Hadamard patterns of +-c give I^T I = 16 c^2 Id, so each entry has sigma_u / (4 c) (covariance
    # sigma^2 (I^T I)^-1). 24 entries within 4.5 sigma each: a false failure once in 6000 runs.
    rate, sigma_p = cfg["sim"]["sensor"]["rate_hz"], cfg["sim"]["sensor"]["noise_sigma_m"]
    hold_s, c = 0.5, j["scale_a"]
    n = int(hold_s * rate) - 1
    dt = 1.0 / rate
    sigma_v = sigma_p * math.sqrt(12.0 / (dt * dt * n * (n * n - 1)))
    p = plant(cfg)
    v_max = p["a5"] * 0.5 * cfg["limits"]["gradient_cap_tpm"] / abs(p["a1"])
    sigma_u = abs(drag_slope(p, v_max)) / p["a5"] * sigma_v
    sigma_a = sigma_u / (4 * c)
    check(0 < c <= 0.5, f"calibrate: excitation {c} A within the 0.5 A limit")
    worst = 0.0
    for r in range(3):
        for k in range(8):
            worst = max(worst, abs(j["actuation_tpm_per_a"][r][k] - true_rows[r][k]) / sigma_a)
    check(worst <= 4.5, f"calibrate: every entry within 4.5 sigma of the true matrix (worst {worst:.2f} sigma, sigma {sigma_a:.3g} T/m/A)")
    reported = max(max(r) for r in j["sigma_tpm_per_a"])
    check(reported <= 1.05 * sigma_a, f"calibrate: reported 1-sigma {reported:.3g} not above the derived {sigma_a:.3g}")
    check(j["rank"] == 3, f"calibrate: rank {j['rank']}")
    snippet = os.path.join(out, "calibrate.snippet.toml")
    check(os.path.exists(snippet), "calibrate: wrote the [coils] snippet")
    if os.path.exists(snippet):
        with open(snippet, "rb") as f:
            m = tomllib.load(f)["coils"]["actuation_tpm_per_a"]
        check(all(abs(m[r][k] - j["actuation_tpm_per_a"][r][k]) < 1e-9 for r in range(3) for k in range(8)),
              "calibrate: the snippet holds the identified matrix")
    rc, j = result(out, "rank_deficient")
    check(rc == 1 and not j["pass"], f"rank_deficient: exit status {rc}, expected 1 (refused)")
    check(any("rank 2" in r for r in j["refusals"]), f"rank_deficient: refusal names rank 2 ({j['refusals']})")
    check(not os.path.exists(os.path.join(out, "rank_deficient.snippet.toml")), "rank_deficient: no snippet written")


def main():
    out, cfg_path = sys.argv[1], sys.argv[2]
    cfg = load_config(cfg_path)
    for judge in (judge_scan, lambda o: judge_wiring(o, cfg), judge_sigint, lambda o: judge_sigint(o, "sigterm"),
                  judge_coil_limit, judge_monitor, judge_refusals,
                  lambda o: judge_calibrate(o, cfg)):
        try:
            judge(out)
        except (OSError, KeyError, ValueError, TypeError) as e:
            check(False, f"{getattr(judge, '__name__', 'judge')}: outputs unreadable: {e!r}")
    judge_limit(out, ["wiring_faults", "wiring_ok", "sigint", "sigterm", "coil_limit", "calibrate", "rank_deficient"])
    print(f"{len(failures)} check(s) failed" if failures else "every check passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
