#!/usr/bin/python3
"""ema-monitor in a real headless Chromium against a real paced simulation (ema-controller --realtime).

usage: browser_test.py CONTROLLER MONITOR CONFIG_DIR PLOT_SCRIPT OUT_DIR

Checks, each printed as it is judged:
  - the plotted points advance (the error plot's points and last time grow while the run goes on);
  - the values shown match the telemetry within the rounding of their display: the page's numbers at one
    sample against the controller's own CSV log row of that cycle (written by another path, the logger
    thread's CSV writer);
  - the state and the fault the scenario injects (a driver emergency at FAULT_S) appear on the page, and
    no later than BOUND_S after the injection is due counted from the controller's start;
  - pause freezes the plots while the samples still arrive, and resume brings them up to date;
  - a second run of the controller (a restart) is picked up by the open page on its own, which says so;
  - the screenshot (OUT_DIR/live-view.png) has non-blank plot areas.
Writes OUT_DIR/live-view.png, OUT_DIR/live-view-run.png (plot_run.py of the same run) and the logs.
"""
import csv
import os
import socket
import subprocess
import sys
import time

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import live_run  # noqa: E402

FAULT_S = 9.0      # [s] the scenario's driver emergency ([sim.faults] emergency_after_s)
DURATION_S = 12.0  # [s] the paced run
# [s] Start-up of the controller (configuration, estimator, runner: well under 1 s) + one sample period
# (10 ms) + the monitor's and the page's hand-over (a WebSocket message, a 100 ms render tick) + this
# test's 100 ms poll, with margin for a loaded host.
BOUND_S = 2.5

failures = []


def check(ok, what):
    print(("pass  " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


PAGE_STATE = """
const S = window.ema.S, p = window.ema.plots;
const txt = (id) => { const e = document.getElementById(id); return e ? e.textContent : null; };
const ids = ['v-t','v-y0','v-y1','v-yd0','v-yd1','v-e0','v-e1','v-unorm','v-cap','v-state','v-latched',
             'v-i0','v-i1','v-i2','v-i3','v-ilim0','conn','banner','v-rate','v-latency'];
const shown = {}; for (const id of ids) shown[id] = txt(id);
return {samples: S.samples, session: S.session, errPoints: p.err ? p.err.data[0].length : 0,
        errLastT: p.err && p.err.data[0].length ? p.err.data[0][p.err.data[0].length - 1] : null,
        events: Array.from(document.querySelectorAll('#events li')).map(li => li.textContent),
        bannerHidden: document.getElementById('banner').classList.contains('hidden'), shown};
"""


def read_csv(path):
    if not os.path.exists(path):
        return {}
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {round(float(r["t_s"]), 6): r for r in rows}


def main():
    controller, monitor, config_dir, plot_script, out = (os.path.abspath(a) for a in sys.argv[1:6])
    os.makedirs(out, exist_ok=True)
    udp_port = live_run.free_port(socket.SOCK_DGRAM)
    http_port = live_run.free_port(socket.SOCK_STREAM)
    scenario = os.path.join(out, "live.toml")
    live_run.write_scenario(scenario, config_dir, udp_port, DURATION_S,
                            f"[sim.faults]\nemergency_after_s = {FAULT_S}\n")
    mon = live_run.start_monitor(monitor, udp_port, http_port, os.path.join(out, "monitor.log"))
    opts = webdriver.ChromeOptions()
    opts.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1500,1250"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
    try:
        driver.get(f"http://127.0.0.1:{http_port}/")
        page = lambda: driver.execute_script(PAGE_STATE)  # noqa: E731
        csv_path = os.path.join(out, "live-run.csv")
        ctl_log = open(os.path.join(out, "controller.log"), "w")
        t0 = time.monotonic()
        ctl = subprocess.Popen([controller, "--scenario", scenario, "--realtime", "--quiet", "--log", csv_path],
                               stdout=ctl_log, stderr=subprocess.STDOUT)
        snapshot = first = second = None
        pause = {}  # the pause button's check: pressed at 6 s, released a second later
        fault_seen_at = fault_page = None
        shot_taken = False
        while ctl.poll() is None:
            s = page()
            wall = time.monotonic() - t0
            t_page = float(s["shown"]["v-t"]) if s["shown"]["v-t"] not in (None, "-") else -1.0
            if first is None and s["errPoints"] > 0 and t_page > 3.0:
                first = s
            if first is not None and second is None and t_page > first["errLastT"] + 1.5:
                second = s
            if snapshot is None and s["shown"]["v-state"] == "tracking" and t_page > 5.0:
                snapshot = s
            if "pressed" not in pause and t_page > 6.0:
                driver.find_element("id", "pause").click()
                pause["pressed"] = (wall, page())
            elif "pressed" in pause and "released" not in pause and wall > pause["pressed"][0] + 1.0:
                pause["held"] = page()
                driver.find_element("id", "pause").click()
                pause["released"] = wall
            elif "released" in pause and "after" not in pause and wall > pause["released"] + 0.6:
                pause["after"] = page()
            if fault_seen_at is None and s["shown"]["v-state"] == "fault" and "driver-emergency" in s["shown"]["v-latched"]:
                fault_seen_at, fault_page = wall, s
            if not shot_taken and t_page > FAULT_S + 1.5:
                driver.save_screenshot(os.path.join(out, "live-view.png"))
                shot_taken = True
            time.sleep(0.1)
        status = ctl.wait()
        ctl_log.close()
        check(status == 5, f"the controller's run ends faulted (exit status {status}, expected 5: the injected emergency)")

        check(first is not None and second is not None and second["errPoints"] > first["errPoints"]
              and second["errLastT"] > first["errLastT"],
              "the plotted points advance: error plot "
              + (f"{first['errPoints']} points to t = {first['errLastT']:.2f} s, then {second['errPoints']} to "
                 f"{second['errLastT']:.2f} s" if first and second else "never drew two snapshots"))

        if "after" in pause:
            p0, held, after = pause["pressed"][1], pause["held"], pause["after"]
            check(held["samples"] > p0["samples"] and held["errLastT"] == p0["errLastT"]
                  and after["errLastT"] > held["errLastT"],
                  f"pause freezes the plots while samples still arrive (last plotted t {p0['errLastT']:.2f} s, "
                  f"still {held['errLastT']:.2f} s a second later with {held['samples'] - p0['samples']} more "
                  f"samples), and resume brings them up to {after['errLastT']:.2f} s")
        else:
            check(False, "the pause button was pressed and released during the run")

        rows = read_csv(csv_path)
        if snapshot is None:
            check(False, "the page showed the tracking state with values")
        else:
            v = snapshot["shown"]
            t = round(float(v["v-t"]), 6)
            row = rows.get(t)
            check(row is not None, f"the shown sample t = {v['v-t']} s is a cycle of the controller's log")
            if row is not None:
                # Display rounding: positions in mm with 3 decimals (half a unit: 0.5 um), the error in um with 1
                # (0.05 um), |u| in mT/m with 3 (0.5 uT/m), currents in A with 3 (0.5 mA); the CSV has 17 digits.
                pairs = [("v-y0", float(row["yhat0_m"]) * 1e3, 5e-4), ("v-y1", float(row["yhat1_m"]) * 1e3, 5e-4),
                         ("v-yd0", float(row["yd0_m"]) * 1e3, 5e-4), ("v-yd1", float(row["yd1_m"]) * 1e3, 5e-4),
                         ("v-unorm", (float(row["u0_tpm"]) ** 2 + float(row["u1_tpm"]) ** 2) ** 0.5 * 1e3, 5e-4)]
                pairs += [(f"v-i{j}", float(row[f"i{j}_a"]), 5e-4) for j in range(4)]
                bad = [f"{k} shows {v[k]}, log {x:.6f}" for k, x, tol in pairs if abs(float(v[k]) - x) > tol + 1e-12]
                check(not bad, f"the values shown at t = {t} s match the log within display rounding"
                      + (": " + "; ".join(bad) if bad else f" ({len(pairs)} values)"))
                check(int(row["state"]) == 3 and v["v-state"] == "tracking",
                      f"the state shown ({v['v-state']}) is the log's (state {row['state']})")

        check(fault_seen_at is not None, "the injected fault appears on the page (state fault, driver-emergency latched)")
        if fault_seen_at is not None:
            t_shown = float(fault_page["shown"]["v-t"])
            check(t_shown >= FAULT_S, f"it appears at loop time {t_shown:.3f} s, not before the injection at {FAULT_S} s")
            late = fault_seen_at - FAULT_S
            check(late <= BOUND_S, f"it appears {late:.2f} s after the injection was due counted from the controller's "
                  f"start (bound {BOUND_S} s)")
            check(any("fault latched: driver-emergency" in e for e in fault_page["events"]),
                  "the event list names the latched fault")

        # A restart: the controller runs again; the open page must follow on its own and say so.
        session_before = page()["session"]
        again = os.path.join(out, "live-restart.toml")
        live_run.write_scenario(again, config_dir, udp_port, 2.0)
        subprocess.run([controller, "--scenario", again, "--realtime", "--quiet"], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=60, check=False)
        time.sleep(0.5)
        s = page()
        check(s["session"] != session_before and any("controller restarted" in e for e in s["events"]),
              "after a restart of the controller the page follows the new session and says so in its events")

        check(shot_taken, "a screenshot was taken after the fault")
        if shot_taken:
            img = Image.open(os.path.join(out, "live-view.png")).convert("RGB")
            for pid in ("xy", "err", "grad"):
                el = driver.find_element("id", pid)
                r = el.rect
                box = img.crop((int(r["x"]), int(r["y"]), int(r["x"] + r["width"]), int(r["y"] + r["height"])))
                colors = box.getcolors(maxcolors=1 << 20) or []
                bg = max(colors)[1] if colors else None
                other = sum(n for n, c in colors if c != bg)
                total = max(1, box.width * box.height)
                # Blank: one colour, or a few pixels of a frame. A drawn plot has lines over a fraction of it.
                check(len(colors) > 8 and other / total > 0.01,
                      f"plot area #{pid} is not blank ({len(colors)} colours, {100 * other / total:.1f} % off its background)")
    finally:
        driver.quit()
        live_run.stop(mon)
    subprocess.run(["/usr/bin/python3", plot_script, os.path.join(out, "live-run.csv"),
                    os.path.join(out, "live-view-run.png")], check=False)
    print(f"artefacts in {out}: live-view.png (the page), live-view-run.png (plot_run.py of the same run)")
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
