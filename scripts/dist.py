"""Builds what users install (make build), into BUILD/:

  dist/ecmaps-<v>-cp3XX-cp3XX-manylinux_*.whl  one wheel per CPython: the whole
      package ecmaps, built by scikit-build-core (pyproject.toml) and repaired
      with auditwheel, so that the libraries _core needs beyond the manylinux
      policy (OpenSubdiv's libosdCPU, libgomp) are inside it (ecmaps.libs/).
  ecmaps-<v>-extension.zip  Blender 4.2+: blender_manifest.toml listing the
      cp311 and cp313 wheels, the shim extension/__init__.py, wheels/.
  ecmaps-<v>-legacy.zip     Blender 3.x to 4.1 (Add-ons > Install): one folder
      ecmaps/ with a _core per CPython (3.10, 3.11) and the vendored libraries
      in ecmaps/libs/ (each _core's RUNPATH set to $ORIGIN/libs).

  python scripts/dist.py BUILD --python 3.11=.venv/bin/python --python 3.13=... [--jobs 2] [--core-dir BUILD]

Each interpreter needs scikit-build-core and pybind11 (scripts/install-deps.sh
puts them in .venv, .venv313, .venv310); auditwheel and patchelf are this
interpreter's (.venv). Fails if auditwheel reports any library outside the
policy left outside a wheel.
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTENSION_PYTHONS = ("3.11", "3.13")  # Blender 4.2-4.5, Blender 5.x
LEGACY_PYTHONS = ("3.10", "3.11")  # official Blender 3.x / 4.0 builds, Debian's 3.4 and 4.1
LEGACY_LIBS = "libs"  # ecmaps/libs/ in the legacy zip


def run(cmd, **kw):
    print("dist: " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def tools_env(jobs):
    env = dict(os.environ)
    # auditwheel runs patchelf: the one pip put beside this interpreter.
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    env["CMAKE_BUILD_PARALLEL_LEVEL"] = str(jobs)
    env["CMAKE_GENERATOR"] = "Unix Makefiles"  # as make build; Ninja is not a dependency
    return env


def build_wheel(build, version, python, jobs, core_dir):
    """Builds and repairs the wheel for one interpreter; returns its path."""
    tag = "cp" + version.replace(".", "")
    raw = os.path.join(build, "dist", "raw", tag)
    shutil.rmtree(raw, ignore_errors=True)
    os.makedirs(raw)
    env = tools_env(jobs)
    run([python, "-m", "pip", "wheel", "-q", "--no-build-isolation", "--no-deps", "--disable-pip-version-check",
         "-w", raw, "--config-settings=build-dir=" + os.path.join(build, "wheel-build", tag)]
        + (["--config-settings=cmake.define.ECMAPS_CORE_DIR=" + core_dir] if core_dir else []) + [ROOT], env=env)
    (wheel,) = glob.glob(os.path.join(raw, "ecmaps-*-%s-%s-*.whl" % (tag, tag)))
    out = os.path.join(build, "dist")
    for old in glob.glob(os.path.join(out, "ecmaps-*-%s-*.whl" % tag)):
        os.remove(old)
    run([sys.executable, "-m", "auditwheel", "repair", "-w", out, wheel], env=env)
    (repaired,) = glob.glob(os.path.join(out, "ecmaps-*-%s-%s-manylinux*.whl" % (tag, tag)))
    show = subprocess.run([sys.executable, "-m", "auditwheel", "show", repaired], env=env, check=True,
                          capture_output=True, text=True).stdout
    with open(os.path.join(out, "auditwheel-show-%s.txt" % tag), "w") as f:
        f.write(show)
    if "external shared libraries" in show or "manylinux" not in show:
        sys.exit("dist: auditwheel show %s:\n%s" % (repaired, show))
    print("dist: %s: %s" % (os.path.basename(repaired), " ".join(show.split()[:12])))
    return repaired


def manifest_with_wheels(names):
    """blender_manifest.toml with `wheels = [...]` (before any [table], so it is a top-level key)."""
    with open(os.path.join(ROOT, "blender_manifest.toml")) as f:
        lines = f.read().splitlines()
    if any(re.match(r"\s*wheels\s*=", line) for line in lines):
        sys.exit("dist: blender_manifest.toml must not list wheels itself; the build adds them")
    entry = ["wheels = ["] + ['  "./wheels/%s",' % n for n in names] + ["]"]
    at = next((i for i, line in enumerate(lines) if line.startswith("[")), len(lines))
    return "\n".join(lines[:at] + entry + lines[at:]) + "\n"


def write_zip(path, entries):
    """entries: (name in the zip, file path or bytes); written whole or not at all."""
    tmp = path + ".tmp"
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name, src in entries:
            if isinstance(src, bytes):
                z.writestr(name, src)
            else:
                z.write(src, name)
    os.replace(tmp, path)
    print("dist: wrote %s (%.1f MB)" % (path, os.path.getsize(path) / 1e6))


def extension_zip(path, wheels):
    names = [os.path.basename(w) for w in wheels]
    entries = [("blender_manifest.toml", manifest_with_wheels(names).encode()),
               ("__init__.py", os.path.join(ROOT, "extension", "__init__.py"))]
    entries += [("wheels/" + n, w) for n, w in zip(names, wheels)]
    write_zip(path, entries)


def legacy_zip(path, wheels, patchelf):
    """The wheels' ecmaps/ merged into one add-on folder, the libraries inside it."""
    with tempfile.TemporaryDirectory() as tmp:
        pkg = os.path.join(tmp, "ecmaps")
        for w in wheels:
            with zipfile.ZipFile(w) as z:
                for name in z.namelist():
                    if name.endswith("/"):
                        continue
                    if name.startswith("ecmaps/"):
                        dest = os.path.join(tmp, name)
                    elif name.startswith("ecmaps.libs/"):
                        dest = os.path.join(pkg, LEGACY_LIBS, name.split("/", 1)[1])
                    else:
                        continue  # dist-info
                    data = z.read(name)
                    if os.path.exists(dest):  # the same file from another wheel: must be identical
                        with open(dest, "rb") as f:
                            if f.read() != data:
                                sys.exit("dist: %s differs between the wheels" % name)
                        continue
                    os.makedirs(os.path.dirname(dest), exist_ok=True)
                    with open(dest, "wb") as f:
                        f.write(data)
        for so in glob.glob(os.path.join(pkg, "_core.cpython-*.so")):
            run([patchelf, "--set-rpath", "$ORIGIN/" + LEGACY_LIBS, so])
        # Each folder has its own entry, "ecmaps/" first: Blender's Install
        # with overwrite removes only the zip's top-level entries before it
        # extracts, and without "ecmaps/" it wrote the new files over the old
        # ones in place, into the _core and libraries the running Blender had
        # mapped (a segfault at the next build, or at exit).
        entries = []
        for root, dirs, files in os.walk(pkg):
            dirs.sort()
            entries.append((os.path.relpath(root, tmp) + "/", b""))
            for name in sorted(files):
                full = os.path.join(root, name)
                entries.append((os.path.relpath(full, tmp), full))
        write_zip(path, entries)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--python", action="append", default=[], metavar="X.Y=INTERPRETER")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--core-dir", default="", help="a build tree whose ecmaps::core the wheels link (CMake ECMAPS_CORE_DIR)")
    args = ap.parse_args()
    pythons = dict(p.split("=", 1) for p in args.python)
    missing = sorted(set(EXTENSION_PYTHONS + LEGACY_PYTHONS) - set(pythons))
    if missing:
        sys.exit("dist: no interpreter given for CPython %s" % ", ".join(missing))
    with open(os.path.join(ROOT, "VERSION")) as f:
        version = f.read().strip()
    build = os.path.abspath(args.build)
    wheels = {v: build_wheel(build, v, os.path.abspath(pythons[v]), args.jobs,
                              os.path.abspath(args.core_dir) if args.core_dir else "") for v in sorted(pythons)}
    patchelf = shutil.which("patchelf", path=tools_env(args.jobs)["PATH"])
    extension_zip(os.path.join(build, "ecmaps-%s-extension.zip" % version), [wheels[v] for v in EXTENSION_PYTHONS])
    legacy_zip(os.path.join(build, "ecmaps-%s-legacy.zip" % version), [wheels[v] for v in LEGACY_PYTHONS], patchelf)
    stale = os.path.join(build, "ecmaps-%s.zip" % version)  # what CMake packed before: CPython 3.11 only, not vendored
    if os.path.exists(stale):
        os.remove(stale)
        print("dist: removed %s (replaced by the -extension and -legacy zips)" % stale)


if __name__ == "__main__":
    main()
