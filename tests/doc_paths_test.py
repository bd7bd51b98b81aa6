#!/usr/bin/python3
"""Every file path that the project's code, scripts and documents cite exists in the repository.

usage: /usr/bin/python3 tests/doc_paths_test.py [REPO]

A cited path is a word such as docs/physics.md or firmware/config/settings.hpp: a top-level folder of the
repository, then a file name with an extension. It must exist from the repository's top or from the
citing file's folder (CMake files and READMEs name their own sub-folders). Not looked for: paths inside a
build directory (build/...), the files the build or a run writes (GENERATED), placeholders in examples
(PLACEHOLDERS) and the files a test creates in its own temporary tree (TEMPORARY).
"""
import os
import re
import subprocess
import sys

ROOTS = ("docs", "control", "hal", "drivers", "firmware", "sim_hal", "bench", "tools", "tests", "scripts",
         "config", "cmake", "toolchains", ".ci")
EXTENSIONS = ("md", "hpp", "cpp", "h", "c", "py", "sh", "bash", "toml", "dbc", "cmake", "txt", "json", "png",
              "evemu")
# Written by the build or by a run, never committed.
GENERATED = {"tests/hil/fault_bits.json"}
PLACEHOLDERS = {"config/NAME.toml", "config/x.toml", "config/OTHER.toml"}
TEMPORARY = {("cmake/tests/board_includes_test.sh", "firmware/loop.hpp"),
             ("cmake/tests/board_includes_test.sh", "drivers/can/x.cpp")}
CITED = re.compile(r"(?<![\w./-])((?:%s)/[\w./-]*?\.(?:%s))(?![\w])" % ("|".join(re.escape(r) for r in ROOTS),
                                                                       "|".join(EXTENSIONS)))


def main():
    repo = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    files = subprocess.run(["git", "-C", repo, "ls-files"], check=True, capture_output=True,
                           text=True).stdout.split()
    missing, cited = [], 0
    for name in files:
        if name == "tests/doc_paths_test.py":  # its own tables name the exceptions
            continue
        path = os.path.join(repo, name)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except (UnicodeDecodeError, IsADirectoryError):
            continue
        for line_no, line in enumerate(text.splitlines(), 1):
            for m in CITED.finditer(line):
                target = m.group(1).rstrip(".")
                if target in GENERATED or target in PLACEHOLDERS or (name, target) in TEMPORARY or "*" in target:
                    continue
                cited += 1
                here = os.path.dirname(path)
                if not (os.path.exists(os.path.join(repo, target)) or os.path.exists(os.path.join(here, target))):
                    missing.append(f"{name}:{line_no}: {target}")
    for m in missing:
        print(f"missing: {m}")
    print(f"{cited} cited paths, {len(missing)} missing")
    return 1 if missing or cited == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
