#!/usr/bin/python3
"""ema-monitor against bad input and unauthorised access, over real sockets.

usage: malformed_test.py MONITOR malformed|access

malformed: datagrams of every malformed kind (empty, short, oversized, wrong magic, version, CRC, kind,
  payload length, field values behind a valid CRC) and 2000 random ones, then one valid datagram built
  here from docs/telemetry.md with Python's own CRC-32 (not the C++ encoder): the monitor keeps running,
  counts each rejection by its reason in /status.json, and accepts the valid one.
access: a page bound beyond loopback without a token is refused at start (exit 2, naming the option); with
  a token file, a request without the token gets 403 and one with it 200.
"""
import os
import random
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import json
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import live_run  # noqa: E402

failures = []


def check(ok, what):
    print(("pass  " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def event_datagram(payload=None, kind=2, version=1, magic=b"EMAT", session=1, seq=0, t_ns=0, fix_crc=True,
                   payload_len=None):
    """docs/telemetry.md: header (magic, version, kind, payload_len, session, sequence, t_ns), payload, CRC-32."""
    if payload is None:
        # A state change from the session's start (255) to idle (2), no faults.
        payload = struct.pack("<BBBBIII", 1, 255, 2, 0, 0, 0, 0)
    n = len(payload) if payload_len is None else payload_len
    body = magic + struct.pack("<BBHIIq", version, kind, n, session, seq, t_ns) + payload
    crc = zlib.crc32(body) if fix_crc else (zlib.crc32(body) ^ 1)
    return body + struct.pack("<I", crc)


def get(url):
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, b""


def wait_counted(http, n, timeout_s=10.0):
    """Waits until the monitor's status counts n datagrams (or the timeout: the check after it then fails)."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        status, body = get(f"http://127.0.0.1:{http}/status.json")
        if status == 200 and json.loads(body or b"{}").get("datagrams", 0) >= n:
            return
        time.sleep(0.01)


def malformed(monitor):
    udp = live_run.free_port(socket.SOCK_DGRAM)
    http = live_run.free_port(socket.SOCK_STREAM)
    log = os.path.join(tempfile.mkdtemp(prefix="ema-monitor-"), "monitor.log")
    mon = live_run.start_monitor(monitor, udp, http, log)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    expected = {
        "wrong_length": [b"", b"\x00", event_datagram()[:27], event_datagram() + b"\x00", os.urandom(3000)],
        "wrong_magic": [event_datagram(magic=b"EMAP")],
        "wrong_version": [event_datagram(version=2)],
        "wrong_CRC": [event_datagram(fix_crc=False)],
        "wrong_kind": [event_datagram(kind=7)],
        "wrong_payload_length": [event_datagram(payload=bytes(12))],
        # Type 9, and a state change to state 8: both outside their ranges, behind a valid CRC.
        "bad_value": [event_datagram(payload=struct.pack("<BBBBIII", 9, 2, 3, 0, 0, 0, 0)),
                      event_datagram(payload=struct.pack("<BBBBIII", 1, 2, 8, 0, 0, 0, 0))],
    }
    sent = 0
    try:
        for group in expected.values():
            for d in group:
                tx.sendto(d, ("127.0.0.1", udp))
                sent += 1
        rng = random.Random(1)
        for i in range(2000):
            # Random bytes of random length; every tenth starts with the magic and version to get past them.
            d = bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 900)))
            if i % 10 == 0:
                d = b"EMAT\x01" + d
            tx.sendto(d, ("127.0.0.1", udp))
            sent += 1
            if i % 20 == 0:
                time.sleep(0.005)  # paced, so that the monitor's receive buffer never overflows
            if i % 100 == 99:
                # And in step with it: a monitor descheduled on a loaded host for longer than a buffer's
                # worth of datagrams would find the kernel had dropped some (not the count under test).
                wait_counted(http, sent)
        tx.sendto(event_datagram(session=77, seq=0), ("127.0.0.1", udp))
        sent += 1
        time.sleep(1.0)
        check(mon.poll() is None, f"the monitor is still running after {sent - 1} malformed datagrams")
        status, body = get(f"http://127.0.0.1:{http}/status.json")
        check(status == 200, f"/status.json answers (HTTP {status})")
        st = json.loads(body or b"{}")
        check(st.get("datagrams") == sent, f"every datagram was counted ({st.get('datagrams')} of {sent})")
        check(st.get("accepted") == 1, f"only the valid one was accepted ({st.get('accepted')})")
        check(st.get("rejected") == sent - 1, f"every other was rejected ({st.get('rejected')} of {sent - 1})")
        for reason, group in expected.items():
            got = st.get("rejected_" + reason, -1)
            # The random datagrams land in these counters too: at least the crafted ones are there.
            check(got >= len(group), f"rejected for {reason.replace('_', ' ')}: {got} (>= the {len(group)} crafted)")
        status, _ = get(f"http://127.0.0.1:{http}/")
        check(status == 200, f"the page is still served (HTTP {status})")
    finally:
        live_run.stop(mon)


def access(monitor):
    http = live_run.free_port(socket.SOCK_STREAM)
    r = subprocess.run([monitor, "--http-bind", "0.0.0.0", "--http-port", str(http), "--telemetry-port",
                        str(live_run.free_port(socket.SOCK_DGRAM))], capture_output=True, text=True, timeout=10)
    check(r.returncode == 2 and "--token-file" in r.stderr,
          f"a page bound to 0.0.0.0 without a token is refused: exit {r.returncode}, {r.stderr.strip()!r}")
    tmp = tempfile.mkdtemp(prefix="ema-monitor-")
    token = "bench-" + os.urandom(12).hex()
    path = os.path.join(tmp, "token")
    with open(path, "w") as f:
        f.write(token + "\n")
    log = open(os.path.join(tmp, "monitor.log"), "w")
    udp = live_run.free_port(socket.SOCK_DGRAM)
    mon = subprocess.Popen([monitor, "--http-bind", "0.0.0.0", "--http-port", str(http), "--telemetry-port", str(udp),
                            "--token-file", path], stdout=log, stderr=subprocess.STDOUT)
    try:
        time.sleep(1.0)
        check(mon.poll() is None, "with a token file it serves on 0.0.0.0")
        status, _ = get(f"http://127.0.0.1:{http}/")
        check(status == 403, f"a request without the token gets HTTP {status} (expected 403)")
        status, _ = get(f"http://127.0.0.1:{http}/?token=wrong-{token}")
        check(status == 403, f"a wrong token gets HTTP {status} (expected 403)")
        status, _ = get(f"http://127.0.0.1:{http}/status.json?token={token}")
        check(status == 200, f"the right token gets HTTP {status} (expected 200)")
    finally:
        live_run.stop(mon)


def main():
    monitor, case = sys.argv[1], sys.argv[2]
    {"malformed": malformed, "access": access}[case](monitor)
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
