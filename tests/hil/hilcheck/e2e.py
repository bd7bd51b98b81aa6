"""The E2E check of a frame (CRC-8 in its last byte), from the reference the drivers' tests share."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'drivers', 'tests'))
from e2e_reference import e2e_ok  # noqa: E402

__all__ = ["e2e_ok"]
