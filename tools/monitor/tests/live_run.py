"""What the live-view tests share: free ports, a paced scenario, the programs started and stopped."""
import os
import socket
import subprocess
import time


def free_port(kind):
    """A port the kernel hands out now (UDP or TCP); another program may take it later, rarely."""
    s = socket.socket(socket.AF_INET, kind)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def write_scenario(path, config_dir, telemetry_port, duration_s, extra=""):
    """The feasible 2-axis joystick scenario, shortened, publishing to telemetry_port.

    The loop runs at 200 Hz instead of 1 kHz: a Debug build integrates the plant in 0.2-0.5 ms per cycle on
    a loaded 2-core host, which at 1 kHz overruns (and three overruns in a row are a fault)."""
    with open(path, "w") as f:
        f.write(f'include = "{os.path.join(config_dir, "feasible_eq29_2d.toml")}"\n'
                f"[loop]\nrate_hz = 200\n[sim]\nduration_s = {duration_s}\n"
                f"[telemetry]\nport = {telemetry_port}\n{extra}")


def start_monitor(monitor, telemetry_port, http_port, log_path):
    log = open(log_path, "w")
    p = subprocess.Popen([monitor, "--telemetry-port", str(telemetry_port), "--http-port", str(http_port)],
                         stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", http_port), timeout=0.5):
                return p
        except OSError:
            if p.poll() is not None:
                raise SystemExit(f"ema-monitor exited with {p.returncode}: {open(log_path).read()}")
            time.sleep(0.1)
    p.kill()
    raise SystemExit("ema-monitor did not serve its page within 10 s")


def stop(p):
    if p.poll() is None:
        p.terminate()
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
