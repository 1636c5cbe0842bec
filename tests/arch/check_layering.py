#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# [arch] The layering rules, checked on the source tree and on the link line of the robot image:
#   control/  includes nothing of hal/, sim_hal/, firmware/, tools/ and no POSIX/Linux header;
#   hal/      includes nothing of sim_hal/, firmware/, tools/;
#   sim_hal/  includes nothing of firmware/, tools/;
#   tools/    includes of firmware/ only the loaders library (firmware/loaders/);
#   strider-fw links no ODE (neither libode nor the ODE world/HAL libraries).
# Usage: check_layering.py SOURCE_DIR [--build-dir DIR] [--self-test]
#   --self-test: copies the tree's sources to a temporary directory, adds one forbidden include of each kind and
#   checks that every one is reported (the checker can fail), then checks the real tree.
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

SOURCE_EXT = (".hpp", ".cpp", ".h", ".cc")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
# Headers of POSIX and Linux (not of the C/C++ standard library): forbidden in control/, which gets time and
# measurements as arguments.
POSIX_HEADERS = {
    "unistd.h", "pthread.h", "sched.h", "fcntl.h", "dlfcn.h", "poll.h", "semaphore.h", "termios.h", "dirent.h",
    "syslog.h", "netdb.h", "ifaddrs.h", "mqueue.h", "spawn.h", "aio.h", "grp.h", "pwd.h", "libgen.h", "glob.h",
    "strings.h", "sys/", "linux/", "net/", "netinet/", "arpa/", "asm/", "bits/",
}
TOP = ("control", "hal", "sim_hal", "firmware", "tools")
# (layer, forbidden include prefixes, allowed exceptions)
RULES = {
    "control": (("hal/", "sim_hal/", "firmware/", "tools/"), ()),
    "hal": (("sim_hal/", "firmware/", "tools/"), ()),
    "sim_hal": (("firmware/", "tools/"), ()),
    "tools": (("firmware/",), ("firmware/loaders/",)),
}


def is_posix(header):
    return any(header == h or (h.endswith("/") and header.startswith(h)) for h in POSIX_HEADERS)


def source_files(root):
    for top in TOP:
        base = os.path.join(root, top)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = [d for d in dirnames if d not in ("node_modules", "__pycache__")]
            for f in sorted(filenames):
                if f.endswith(SOURCE_EXT):
                    path = os.path.join(dirpath, f)
                    yield top, os.path.relpath(path, root)


def include_violations(root):
    out = []
    for layer, rel in source_files(root):
        if layer not in RULES:
            continue
        forbidden, allowed = RULES[layer]
        with open(os.path.join(root, rel), encoding="utf-8", errors="replace") as fh:
            for n, line in enumerate(fh, 1):
                m = INCLUDE.match(line)
                if not m:
                    continue
                header = m.group(2)
                if any(header.startswith(p) for p in forbidden) and not any(header.startswith(a) for a in allowed):
                    out.append(f"{rel}:{n}: {layer}/ must not include \"{header}\"")
                elif layer == "control" and m.group(1) == "<" and is_posix(header):
                    out.append(f"{rel}:{n}: control/ must not include the POSIX/Linux header <{header}>")
    return out


def link_violations(build):
    """strider-fw: no ODE in its link command (Ninja) nor in its dynamic dependencies."""
    exe = os.path.join(build, "firmware", "strider-fw")
    if not os.path.exists(exe):
        return [f"{exe} is not built: cannot check its link line"]
    out = []
    ninja = shutil.which("ninja")
    if ninja and os.path.exists(os.path.join(build, "build.ninja")):
        cmds = subprocess.run([ninja, "-C", build, "-t", "commands", "firmware/strider-fw"], capture_output=True,
                              text=True, check=True).stdout.strip().splitlines()
        link = cmds[-1] if cmds else ""
        if "strider-fw" not in link:
            out.append("cannot find the link command of strider-fw in the Ninja commands")
        for bad in ("libode", "-lode", "sim_world", "sim_hal", "libstrider_campaign"):
            if bad in link:
                out.append(f"strider-fw's link line names {bad}")
    needed = subprocess.run(["readelf", "-d", exe], capture_output=True, text=True, check=True).stdout
    for line in needed.splitlines():
        if "(NEEDED)" in line and "libode" in line:
            out.append(f"strider-fw needs {line.split('[')[-1].rstrip(']')} at run time")
    return out


def self_test(root):
    """The checker must report one violation of each kind in a copy of the tree."""
    injected = {
        "control/core/status.hpp": '#include "hal/joint_bus.hpp"\n',
        "control/model/robot_model.cpp": "#include <unistd.h>\n",
        "hal/joint_bus.hpp": '#include "sim_hal/sim_hal.hpp"\n',
        "sim_hal/sim_hal.hpp": '#include "firmware/runtime/rt_loop.hpp"\n',
        "tools/busim/busim_main.cpp": '#include "firmware/runtime/rt_loop.hpp"\n',
    }
    with tempfile.TemporaryDirectory() as tmp:
        for top in TOP:
            shutil.copytree(os.path.join(root, top), os.path.join(tmp, top),
                            ignore=shutil.ignore_patterns("node_modules", "*.png", "*.urdf", "*.yaml"))
        clean = include_violations(tmp)
        for rel, line in injected.items():
            with open(os.path.join(tmp, rel), "a", encoding="utf-8") as fh:
                fh.write(line)
        found = [v for v in include_violations(tmp) if v not in clean]
    missing = [rel for rel in injected if not any(v.startswith(rel + ":") for v in found)]
    for v in found:
        print(f"self-test: reported as expected: {v}")
    return [f"self-test: the injected include in {rel} was not reported" for rel in missing]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("source")
    ap.add_argument("--build-dir")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    problems = []
    if a.self_test:
        problems += self_test(a.source)
    inc = include_violations(a.source)
    problems += inc
    files = sum(1 for _ in source_files(a.source))
    print(f"includes: {files} source files checked, {len(inc)} violation(s)")
    if a.build_dir:
        lnk = link_violations(a.build_dir)
        problems += lnk
        print(f"strider-fw link line and dynamic dependencies: {len(lnk)} violation(s)")
    for p in problems:
        print("FAIL " + p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
