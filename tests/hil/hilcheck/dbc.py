"""hil.dbc: every captured frame is in the DBC, has its length, decodes, and passes its E2E check.

  hil_check.py dbc WORK NAME DBC_FILE
"""
import os

from .e2e import e2e_ok
from .report import done, fail, ok
from .run import read_dump


def case_dbc(work, name, dbc_path):
    import canmatrix
    import canmatrix.formats
    db = canmatrix.formats.loadp_flat(dbc_path)
    frames = read_dump(os.path.join(work, name + ".dump"))
    if len(frames) < 1000:
        fail(f"only {len(frames)} frames captured")
    kinds, bad = {}, 0
    for t, can_id, data in frames:
        fr = db.frame_by_id(canmatrix.ArbitrationId(id=can_id, extended=False))
        if fr is None:
            bad += 1
            if bad <= 5:
                fail(f"0x{can_id:03X} at {t:.6f}: not in the DBC")
            continue
        if len(data) != fr.size:
            bad += 1
            if bad <= 5:
                fail(f"{fr.name} at {t:.6f}: {len(data)} bytes, DBC says {fr.size}")
            continue
        try:
            sig = fr.decode(data)
        except Exception as e:  # noqa: BLE001 - report any decoder complaint
            bad += 1
            fail(f"{fr.name} at {t:.6f}: DBC decode failed: {e}")
            continue
        if "E2E_CRC" in sig and not e2e_ok(can_id, data):
            bad += 1
            if bad <= 5:
                fail(f"{fr.name} at {t:.6f}: E2E CRC 0x{data[-1]:02X} does not match")
            continue
        kinds[fr.name] = kinds.get(fr.name, 0) + 1
    print("frames by message:", ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())))
    for need in ("SYNC", "NMT"):
        if not any(k.startswith(need) for k in kinds):
            fail(f"no {need} frame captured")
    for prefix in ("SETPOINT", "HEARTBEAT", "STATUS"):
        if not any(k.startswith(prefix) for k in kinds):
            fail(f"no {prefix} frame captured")
    if bad == 0:
        ok(f"all {len(frames)} captured frames decode with the DBC and pass their E2E check")
    done()
