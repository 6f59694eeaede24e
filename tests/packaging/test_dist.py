"""Checks what make build wrote for users (make test-packaging):

- one repaired wheel per CPython (3.10, 3.11, 3.13) whose `auditwheel show`
  names no library outside the manylinux policy;
- the extension zip: a manifest listing exactly the cp311 and cp313 wheels it
  carries, for linux-x64 and Blender 4.2+; the shim __init__.py;
- the legacy zip: one folder ecmaps/ with a _core per CPython (3.10, 3.11) and
  the vendored libraries in ecmaps/libs/, nothing from the system;
- each wheel installed with pip (--target) and the legacy zip unpacked, then
  imported and run by each interpreter (tests/packaging/check_import.py);
- that check failing on build/ecmaps/, which links the system's libraries.

    python tests/packaging/test_dist.py BUILD --python 3.10=PY --python 3.11=PY --python 3.13=PY
"""
import argparse
import glob
import os
import re
import shutil
import subprocess
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None


def wheels(build):
    found = {}
    for w in glob.glob(os.path.join(build, "dist", "ecmaps-*-cp3*-manylinux_*_x86_64.whl")):
        m = re.search(r"-cp3(\d+)-cp3\1-", os.path.basename(w))
        found["3." + m.group(1)] = w
    return found


def check_auditwheel(wheel):
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"])
    show = subprocess.run([sys.executable, "-m", "auditwheel", "show", wheel], capture_output=True, text=True,
                          check=True, env=env).stdout
    text = " ".join(show.split())
    assert re.search(r'consistent with the following platform tag: "manylinux_2_\d+_x86_64"', text), show
    assert "external shared libraries" not in text, show
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
    libs = sorted(n for n in names if n.startswith("ecmaps.libs/") and not n.endswith("/"))
    assert any("libosdCPU" in n for n in libs) and any("libgomp" in n for n in libs), libs
    print("test_dist: %s: %s, vendored %s" % (os.path.basename(wheel), re.search(r'"(manylinux[^"]+)"', text)
                                               .group(1), ", ".join(os.path.basename(n) for n in libs)))


def check_extension_zip(path, wheel_files):
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        manifest = tomllib.loads(z.read("blender_manifest.toml").decode())
    assert "__init__.py" in names, names
    assert manifest["id"] == "ecmaps" and manifest["type"] == "add-on", manifest
    assert manifest["platforms"] == ["linux-x64"], manifest["platforms"]
    assert manifest["blender_version_min"] == "4.2.0", manifest["blender_version_min"]
    want = sorted("./wheels/" + os.path.basename(wheel_files[v]) for v in ("3.11", "3.13"))
    assert sorted(manifest["wheels"]) == want, (manifest["wheels"], want)
    for w in manifest["wheels"]:
        assert w[2:] in names, (w, names)
    print("test_dist: %s: wheels %s" % (os.path.basename(path), ", ".join(manifest["wheels"])))


def check_legacy_zip(path, unpack):
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        shutil.rmtree(unpack, ignore_errors=True)
        z.extractall(unpack)
    assert {n.split("/", 1)[0] for n in names} == {"ecmaps"}, "one top-level folder ecmaps/"
    cores = sorted(n for n in names if re.match(r"ecmaps/_core\.cpython-3\d+-x86_64-linux-gnu\.so$", n))
    assert cores == ["ecmaps/_core.cpython-310-x86_64-linux-gnu.so", "ecmaps/_core.cpython-311-x86_64-linux-gnu.so"], cores
    assert "ecmaps/blender_manifest.toml" not in names  # a legacy add-on, not an extension
    for core in cores:
        dyn = subprocess.run(["readelf", "-d", os.path.join(unpack, core)], capture_output=True, text=True,
                             check=True).stdout
        assert re.search(r"\((RUNPATH|RPATH)\).*\[\$ORIGIN/libs\]", dyn), dyn
    print("test_dist: %s: %s" % (os.path.basename(path), ", ".join(os.path.basename(c) for c in cores)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("--python", action="append", default=[], metavar="X.Y=INTERPRETER")
    args = ap.parse_args()
    pythons = dict(p.split("=", 1) for p in args.python)
    build = os.path.abspath(args.build)
    with open(os.path.join(ROOT, "VERSION")) as f:
        version = f.read().strip()
    found = wheels(build)
    assert sorted(found) == ["3.10", "3.11", "3.13"], found
    for v in sorted(found):
        check_auditwheel(found[v])
    check_extension_zip(os.path.join(build, "ecmaps-%s-extension.zip" % version), found)
    unpack = os.path.join(build, "test-legacy")
    check_legacy_zip(os.path.join(build, "ecmaps-%s-legacy.zip" % version), unpack)
    check = os.path.join(HERE, "check_import.py")
    for v in sorted(found):  # as an API user: pip install the wheel
        target = os.path.join(build, "test-wheel", "cp" + v.replace(".", ""))
        shutil.rmtree(target, ignore_errors=True)
        subprocess.run([pythons[v], "-m", "pip", "install", "-q", "--disable-pip-version-check", "--no-deps",
                        "--no-index", "--target", target, found[v]], check=True)
        subprocess.run([pythons[v], check, target, v], check=True)
    for v in ("3.10", "3.11"):  # the legacy zip's folder, by each Python it carries a core for
        subprocess.run([pythons[v], check, unpack, v], check=True)
    # The check can fail: build/ecmaps/ (the developers' CMake build, not
    # repaired) links the system's OpenSubdiv and libgomp, and must be caught.
    bad = subprocess.run([pythons["3.11"], check, build, "3.11"], capture_output=True, text=True)
    assert bad.returncode != 0 and "resolves to the system's" in bad.stderr and "libosdCPU" in bad.stderr, \
        "check_import.py passed a core that links the system's OpenSubdiv:\n" + bad.stdout + bad.stderr
    print("test_dist: check_import.py refuses build/ecmaps/_core (system OpenSubdiv and libgomp), as it must")
    print("test_dist: ok")


if __name__ == "__main__":
    main()
