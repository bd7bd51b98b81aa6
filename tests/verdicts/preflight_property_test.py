#!/usr/bin/python3
"""Pre-flight tells the truth: over the shipped simulated scenarios and generated mutations of them (tracker
rate, latency and noise, the estimator's limits, workspace, current limits, tuning), `--check-config` says
"configuration valid" (no error, no warning) for those whose one-second run arms and latches no
fault; a refusal names the setting the mutation changed; a warning (no promise about the run) names
its file and setting. (That each refused rule would fault is shown
in-process by tests/config/test_preflight_claims.cpp, which runs the mutated configuration past the
check.)

usage: /usr/bin/python3 tests/verdicts/preflight_property_test.py EMA_CONTROLLER CONFIG_DIR
"""
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def run(exe, args):
    p = subprocess.run([exe] + args, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


def shipped_sim_scenarios(exe, config):
    """The shipped scenarios that run on the simulated HAL as they stand (the HIL one runs over CAN)."""
    out = []
    for path in sorted(glob.glob(os.path.join(config, "*.toml"))):
        rc, text = run(exe, ["--check-config", path])
        if rc == 0 and "hal.kind = \"sim\"" in text:
            out.append(path)
    return out


# (name, TOML appended after the include, the setting a refusal must name). Each is a fact a bench might
# get wrong; together they cross every pre-flight rule from both sides.
MUTATIONS = [
    ("as shipped", "", None),
    ("tracker 30 Hz, told 30 Hz, 30 ms", "[estimator]\nmeasurement_rate_hz = 30\nmax_latency_s = 0.03\n"
     "[sim.sensor]\nrate_hz = 30\nlatency_s = 0.03\n", "sim.sensor"),
    ("tracker 30 Hz, told 100 Hz", "[sim.sensor]\nrate_hz = 30\n", "sim.sensor.rate_hz"),
    ("tracker 50 Hz, told 100 Hz", "[sim.sensor]\nrate_hz = 50\n", "sim.sensor.rate_hz"),
    ("tracker 200 Hz, told 100 Hz", "[sim.sensor]\nrate_hz = 200\n", "sim.sensor.rate_hz"),
    ("tracker 100 Hz, told 30 Hz", "[estimator]\nmeasurement_rate_hz = 30\n", "sim.sensor.rate_hz"),
    ("latency 0", "[sim.sensor]\nlatency_s = 0.0\n", "sim.sensor.latency_s"),
    ("latency 25 ms of 30", "[sim.sensor]\nlatency_s = 0.025\n", "sim.sensor.latency_s"),
    ("latency 40 ms of 30", "[sim.sensor]\nlatency_s = 0.040\n", "sim.sensor.latency_s"),
    ("latency 40 ms of 50", "[estimator]\nmax_latency_s = 0.05\n[sim.sensor]\nlatency_s = 0.040\n",
     "sim.sensor"),
    ("noise 2x", "[sim.sensor]\nnoise_sigma_m = 20e-6\n", "sim.sensor.noise_sigma_m"),
    ("noise 10x", "[sim.sensor]\nnoise_sigma_m = 100e-6\n", "sim.sensor.noise_sigma_m"),
    ("noise 10x, told", "[estimator]\nmeasurement_sigma_m = 100e-6\n[sim.sensor]\nnoise_sigma_m = 100e-6\n",
     "sim.sensor.noise_sigma_m"),
    ("starvation shorter than a frame", "[estimator]\nstarvation_s = 0.02\n", "estimator.starvation_s"),
    ("divergence limit below the prior", "[estimator]\nmax_position_sigma_m = 1e-4\n",
     "estimator.max_position_sigma_m"),
    ("loose health limits", "[estimator]\nstarvation_s = 0.5\nmax_position_sigma_m = 1e-2\n", "estimator"),
    ("start outside the workspace", "[sim]\ninitial_position_m = @START_OUT@\n", "sim.initial_position_m"),
    ("tight workspace", "[supervisor]\nworkspace_min_m = @LO@\nworkspace_max_m = @HI@\n", "supervisor"),
    ("current limits 1/20", "[coils]\ncurrent_limit_a = @LOW_I@\n", "limits.max_speed_mps"),
    ("current limits 1/20, slow reference", "[coils]\ncurrent_limit_a = @LOW_I@\n"
     "[limits]\nmax_speed_mps = 1e-4\nmax_accel_mps2 = 1e-3\n", "coils"),
    ("paper's integral rule", "[tuning]\nintegral_rule = \"paper\"\n", "tuning"),
]


def axes_of(text):
    """The scenario's axis count, from the settings --check-config printed as read."""
    for line in text.splitlines():
        if line.strip().startswith("axes.count = "):
            return int(line.split("=")[1].split()[0])
    raise RuntimeError("no axes.count in --check-config output")


def coils_of(text):
    for line in text.splitlines():
        if line.strip().startswith("coils.current_limit_a = "):
            inside = line.split("=", 1)[1].split("[", 1)[1].split("]", 1)[0]  # "[5, 5] A"
            return [float(v) for v in inside.split(",")]
    raise RuntimeError("no coils.current_limit_a in --check-config output")


def fill(text, axes, limits):
    # Start 1 cm beyond the +x wall of the default +-5 cm box; a box of +-2 mm that the start (0) is in.
    start = [0.06] + [0.0] * (axes - 1)
    return (text.replace("@START_OUT@", str(start)).replace("@LO@", str([-0.002] * axes))
            .replace("@HI@", str([0.002] * axes)).replace("@LOW_I@", str([i / 20.0 for i in limits])))


def judge(exe, tmp, base, name, extra, key):
    path = os.path.join(tmp, "m.toml")
    with open(path, "w") as f:
        # One second of the run: what the property speaks of.
        f.write(f'include = "{base}"\n{extra}\n[sim]\nduration_s = 1.0\n' if "[sim]\n" not in extra else
                f'include = "{base}"\n' + extra.replace("[sim]\n", "[sim]\nduration_s = 1.0\n", 1))
    rc, out = run(exe, ["--check-config", path])
    clean = rc == 0 and "configuration valid\n" in out and "warning:" not in out
    label = f"{os.path.basename(base)} / {name}"
    if rc == 0:
        js = os.path.join(tmp, "m.json")
        if os.path.exists(js):
            os.remove(js)
        run_rc, run_out = run(exe, ["--scenario", path, "--quiet", "--summary-json", js])
        s = json.load(open(js)) if os.path.exists(js) else {}
        armed = s.get("closed_loop_cycles", 0) > 0
        faulted = s.get("fault_flags", 1) != 0
        if clean:
            check(armed and not faulted, f"{label}: valid, and the run armed ({armed}) without a fault "
                                         f"({s.get('faults')}, verdict {s.get('verdict')!r})")
        else:
            # Warnings promise nothing about the first second; each must name the file and the setting.
            warns = [w for w in out.splitlines() if w.startswith("warning:")]
            named = all(re.match(r"warning: \S+\.toml(:\d+)?: [a-z_]+(\.[a-z_]+)*[ :]", w) for w in warns)
            check(named, f"{label}: valid with {len(warns)} warning(s), each naming its file and setting")
            for w in out.splitlines():
                if w.startswith("warning:"):
                    print(f"      {w}")
            print(f"      (armed {armed}, faults {s.get('faults')})")
    elif rc == 3:
        reason = out.strip().splitlines()[-1]
        check(key is not None and key in reason, f"{label}: refused, naming {key}: {reason}")
    else:
        check(False, f"{label}: --check-config exit {rc}: {out[-300:]}")


def main():
    exe, config = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    scenarios = shipped_sim_scenarios(exe, config)
    check(len(scenarios) >= 5, f"{len(scenarios)} shipped simulated scenarios found")
    with tempfile.TemporaryDirectory() as tmp:
        for base in scenarios:
            _, text = run(exe, ["--check-config", base])
            axes, limits = axes_of(text), coils_of(text)
            for name, extra, key in MUTATIONS:
                judge(exe, tmp, base, name, fill(extra, axes, limits), key)
    print(f"{len(failures)} check(s) failed" if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
