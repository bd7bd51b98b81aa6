#!/usr/bin/python3
"""A second sender on the controller's setpoint identifier, for hil.foreign_sender (tests/hil/hil_test.sh):
the payload FORGED on 0x201, which no controller sends (its E2E trailer is not valid), through python-can on
SocketCAN. Prints the CLOCK_REALTIME instant of each frame it sends.

  forger.py IFACE flood                 a frame every 10 ms until SIGTERM
  forger.py IFACE when-tracking         one frame once the controller has commanded current on 0x201 for
                                        0.2 s (exit 3 if it has not within 10 s)
"""
import signal
import sys
import time

import can

FORGED_ID = 0x201
FORGED = bytes.fromhex("DEADBEEFDEADBEEF")


def counts(data):
    """The four signed 12-bit setpoints of a group frame, at bits 12k..12k+11 (docs/can-protocol.md)."""
    v = int.from_bytes(bytes(data[:6]), "little")
    return [(c - 4096 if c & 0x800 else c) for c in ((v >> (12 * k)) & 0xFFF for k in range(4))]


def send(bus):
    bus.send(can.Message(arbitration_id=FORGED_ID, data=FORGED, is_extended_id=False))
    print(f"forged {time.time_ns()}", flush=True)


def main():
    iface, mode = sys.argv[1], sys.argv[2]
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    with can.Bus(interface="socketcan", channel=iface,
                 can_filters=[{"can_id": FORGED_ID, "can_mask": 0x7FF}]) as bus:
        if mode == "flood":
            while True:
                send(bus)
                time.sleep(0.01)
        # The case starts the controller once this line is out: inside User-Mode Linux the interpreter and
        # python-can take seconds to load, longer than the controller's whole 4 s run on a slow moment.
        print("listening", flush=True)
        deadline = time.monotonic() + 10.0
        since = None
        while time.monotonic() < deadline:
            m = bus.recv(0.1)
            if m is None or len(m.data) != 8 or bytes(m.data) == FORGED:
                continue
            if any(c != 0 for c in counts(m.data)):
                since = since or time.monotonic()
                if time.monotonic() - since >= 0.2:
                    send(bus)
                    return 0
            else:
                since = None
        print("the controller never commanded current", flush=True)
        return 3


if __name__ == "__main__":
    sys.exit(main())
