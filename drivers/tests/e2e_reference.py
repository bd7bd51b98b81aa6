"""Independent reference of the coil protocol's end-to-end protection (docs/can-protocol.md), for the
Python checkers: CRC-8/SAE-J1850 (polynomial 0x1D, init 0xFF, final XOR 0xFF; check value of
"123456789" is 0x4B) over the data ID 0xE000 + CAN ID (little-endian, not sent) and the payload before
the CRC byte, which is the last byte of the frame."""


def crc8_sae_j1850(data):
    reg = 0xFF
    for b in data:
        reg ^= b
        for _ in range(8):
            reg = ((reg << 1) ^ 0x1D) & 0xFF if reg & 0x80 else (reg << 1) & 0xFF
    return reg ^ 0xFF


def e2e_crc(can_id, payload):
    """The CRC byte a frame with this ID and payload (CRC byte included, last) must carry."""
    data_id = 0xE000 + can_id
    return crc8_sae_j1850(bytes([data_id & 0xFF, data_id >> 8]) + bytes(payload[:-1]))


def e2e_ok(can_id, payload):
    return e2e_crc(can_id, payload) == payload[-1]


assert crc8_sae_j1850(b"123456789") == 0x4B  # the catalogue's check value
