"""Writes a fuzzer's seed files, for the corpus generators (docs/fuzzing.md)."""
import os
import sys


def output_dir(default_dir):
    """The folder given as the first command-line argument, or default_dir."""
    return sys.argv[1] if len(sys.argv) > 1 else default_dir


def write_seeds(folder, seeds):
    """Writes {file name: bytes} into folder (created if missing)."""
    os.makedirs(folder, exist_ok=True)
    for name, data in seeds.items():
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)
