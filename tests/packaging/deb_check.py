#!/usr/bin/python3
"""The Debian packages as CPack builds them from BUILD_DIR (the targets must be built: scripts/package.sh
or the full build).

  deb_check.py BUILD_DIR

Builds both packages into a scratch folder and checks, for each: its name, architecture (the build's,
from its compiler's triplet) and version (a valid Debian version, the one git gives); its dependencies
computed by dpkg-shlibdeps (libc6 is among them); the files it must hold; every file under /etc listed as
a conffile; and lintian reporting no error and no warning. Exit status: 0 passed, 1 failed.
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

MUST_HOLD = {
    "ema-controller": [
        "./usr/bin/ema-controller", "./usr/bin/ema-can-link", "./usr/bin/emactl",
        "./usr/lib/ema-controller/ema-can-link-up",
        "./lib/systemd/system/ema-controller.service", "./lib/systemd/system/ema-can-link.service",
        "./usr/lib/sysusers.d/ema-controller.conf", "./lib/udev/rules.d/60-ema-controller.rules",
        "./etc/ema-controller/controller.toml", "./etc/ema-controller/hil_feasible_eq29_1d.toml",
        "./usr/share/ema-controller/ema_coils.dbc", "./usr/share/doc/ema-controller/copyright",
        "./usr/share/doc/ema-controller/changelog.gz", "./usr/share/doc/ema-controller/README.md",
    ],
    "ema-bench-sim": [
        "./usr/bin/ema-bench-sim", "./usr/share/doc/ema-bench-sim/copyright",
        "./usr/share/doc/ema-bench-sim/changelog.gz",
    ],
}
NOT_IN_CONTROLLER = ["./usr/bin/ema-bench-sim"]  # the emulated bench belongs to test benches


def out(*cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def cache_value(build, key):
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            if line.startswith(key + ":"):
                return line.split("=", 1)[1].strip()
    return ""


class Checks:
    def __init__(self):
        self.failed = 0

    def check(self, ok, what):
        print(("ok: " if ok else "FAIL: ") + what)
        self.failed += not ok


def main():
    build = os.path.abspath(sys.argv[1])
    arch = cache_value(build, "EMA_DEB_ARCH")
    triplet = cache_value(build, "EMA_DEB_TRIPLET")
    scratch = tempfile.mkdtemp(prefix="ema-deb.")
    c = Checks()
    try:
        env = dict(os.environ, DEB_HOST_ARCH=arch)
        subprocess.run(["cpack", "-G", "DEB", "--config", "CPackConfig.cmake", "-B", scratch], cwd=build, env=env,
                       check=True, stdout=subprocess.DEVNULL)
        debs = sorted(glob.glob(os.path.join(scratch, "*.deb")))
        # The architecture dpkg gives the compiler's triplet (dpkg-architecture), asked independently here.
        want_arch = out("dpkg-architecture", "-t", triplet, "-qDEB_HOST_ARCH").strip()
        c.check(arch == want_arch, f"architecture {arch} is the one of the build's triplet {triplet}")
        names = {}
        for deb in debs:
            f = {k: out("dpkg-deb", "-f", deb, k).strip() for k in ("Package", "Version", "Architecture", "Depends")}
            names[f["Package"]] = (deb, f)
        c.check(sorted(names) == sorted(MUST_HOLD), f"packages {sorted(names)}")
        head = out("git", "rev-parse", "--short=12", "HEAD", cwd=os.path.dirname(os.path.abspath(__file__))).strip()
        for name, (deb, f) in sorted(names.items()):
            c.check(f["Architecture"] == want_arch, f"{name}: Architecture {f['Architecture']}")
            valid = subprocess.run(["dpkg", "--validate-version", f["Version"]], capture_output=True).returncode == 0
            c.check(valid and "-" not in f["Version"], f"{name}: Version {f['Version']} is a valid native version")
            # git describe: with no tag X.Y.Z~gitN.gHASH, after a tag X.Y.Z+gitN.gHASH, on a tag X.Y.Z.
            on_tag = re.fullmatch(r"[0-9][0-9.]*(\.dirty)?", f["Version"]) is not None
            c.check(on_tag or f".g{head}" in f["Version"], f"{name}: the version names HEAD ({head}) or its tag")
            c.check(re.search(r"(^|, )libc6 \(>= ", f["Depends"]) is not None,
                    f"{name}: Depends from dpkg-shlibdeps: {f['Depends']}")
            files = {line.split()[-1] for line in out("dpkg-deb", "-c", deb).splitlines()}
            missing = [p for p in MUST_HOLD[name] if p not in files]
            c.check(not missing, f"{name}: holds {len(MUST_HOLD[name])} expected files" +
                    (f"; missing {missing}" if missing else ""))
            if name == "ema-controller":
                stray = [p for p in NOT_IN_CONTROLLER if p in files]
                c.check(not stray, f"{name}: holds nothing of the bench {stray}")
                etc = sorted(p[1:] for p in files if p.startswith("./etc/") and not p.endswith("/"))
                ctrl = os.path.join(scratch, "ctrl")
                subprocess.run(["dpkg-deb", "-e", deb, ctrl], check=True)
                with open(os.path.join(ctrl, "conffiles")) as cf:
                    conffiles = sorted(cf.read().split())
                c.check(etc == conffiles, f"{name}: the {len(etc)} files under /etc are its conffiles")
        lint = subprocess.run(["lintian", "--fail-on", "error,warning", *debs], capture_output=True, text=True)
        report = [l for l in (lint.stdout + lint.stderr).splitlines() if "root privileges" not in l]
        c.check(lint.returncode == 0 and not report, "lintian: no error, no warning" +
                ("" if not report else "\n" + "\n".join(report)))
    finally:
        shutil.rmtree(scratch)
    sys.exit(1 if c.failed else 0)


if __name__ == "__main__":
    main()
