"""Proof that an installed ecmaps._core is self-contained (make test).

check() asks the dynamic linker (ldd) where every library the installed _core
needs resolves, and the running process (/proc/self/maps) which files it has
mapped: everything must lie inside the installed package, or be a system C /
C++ runtime library (libc, libm, libstdc++, libgcc_s, ld-linux, libpthread,
libdl). OpenSubdiv or libgomp from the system fails the check. Plain Python,
used inside Blender (tests/blender/test_install.py) and outside it.
"""
import os
import re
import subprocess

SYSTEM_RUNTIME = ("linux-vdso.so", "libc.so", "libm.so", "libstdc++.so", "libgcc_s.so", "ld-linux",
                  "libpthread.so", "libdl.so")
VENDORED = re.compile(r"/lib(osdCPU|gomp)[^/]*$")  # what the zip must bring itself


def mapped_files():
    """The files this process has mapped (shared libraries among them)."""
    files = set()
    with open("/proc/self/maps") as f:
        for line in f:
            parts = line.split(None, 5)
            if len(parts) == 6 and parts[5].startswith("/"):
                files.add(parts[5].strip())
    return files


def ldd(path):
    """[(soname, resolved path or None)] of everything path loads, transitively."""
    out = subprocess.run(["ldd", path], capture_output=True, text=True, check=True).stdout
    found = []
    for line in out.splitlines():
        line = line.strip()
        m = re.match(r"(\S+) => (not found|(\S+) \(0x[0-9a-f]+\))$", line)
        if m:
            found.append((m.group(1), m.group(3)))
            continue
        m = re.match(r"(\S+) \(0x[0-9a-f]+\)$", line)  # the vdso, or ld-linux by its path
        if m:
            lib = m.group(1)
            found.append((os.path.basename(lib), lib if lib.startswith("/") else "[vdso]"))
    return found


def check(core_file, root, mapped_before=()):
    """Raises AssertionError naming every library of core_file that resolves
    outside root and is no system runtime library, any system OpenSubdiv or
    libgomp it resolves to or this process mapped since mapped_before, and a
    vendored OpenSubdiv or libgomp not mapped. Returns report lines."""
    root = os.path.realpath(root)

    def inside(path):
        return os.path.realpath(path).startswith(root + os.sep)

    assert inside(core_file), "the loaded _core %s is not inside %s" % (core_file, root)
    problems, report = [], ["_core: %s" % core_file]
    for name, path in ldd(core_file):
        if path is None:
            problems.append("%s: not found" % name)
        elif path == "[vdso]":
            continue
        elif inside(path):
            report.append("  %s => %s (in the package)" % (name, path))
        elif VENDORED.search(path):
            problems.append("%s resolves to the system's %s" % (name, path))
        elif os.path.basename(path).startswith(SYSTEM_RUNTIME):
            report.append("  %s => %s (system runtime)" % (name, path))
        else:
            problems.append("%s resolves outside the package, to %s" % (name, path))
    mapped = mapped_files()
    for lib in ("libosdCPU", "libgomp"):
        mine = sorted(p for p in mapped if inside(p) and os.path.basename(p).startswith(lib))
        if not mine:
            problems.append("no %s from inside %s is mapped" % (lib, root))
        report.append("  mapped: %s" % ", ".join(mine))
    for path in sorted(mapped - set(mapped_before)):
        if VENDORED.search(path) and not inside(path):
            problems.append("the process mapped the system's %s" % path)
    assert not problems, "_core is not self-contained:\n  " + "\n  ".join(problems)
    return report
