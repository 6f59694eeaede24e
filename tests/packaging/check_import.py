"""Imports ecmaps as an API user does, from a folder given first on sys.path
(a wheel installed with `pip install --target DIR`, or the legacy zip
unpacked), runs the pipeline through OpenSubdiv, and proves the loaded _core
self-contained (vendoring.check). make test, per interpreter:

    python tests/packaging/check_import.py DIR [X.Y]   (X.Y: the CPython it must be)
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DIR = os.path.abspath(sys.argv[1])
sys.path.insert(0, DIR)
sys.path.insert(1, HERE)
import vendoring  # noqa: E402

before = vendoring.mapped_files()
import numpy as np  # noqa: E402

before |= vendoring.mapped_files()  # numpy's own libraries are not ours to judge
import ecmaps  # noqa: E402

if len(sys.argv) > 2:
    assert "%d.%d" % sys.version_info[:2] == sys.argv[2], sys.version
assert ecmaps.core_import_error() is None, ecmaps.core_import_error()
assert os.path.dirname(os.path.abspath(ecmaps.__file__)) == os.path.join(DIR, "ecmaps"), ecmaps.__file__


def torus(n=24, m=12, R=1.0, r=0.35):
    u, v = np.meshgrid(np.arange(n) * 2 * np.pi / n, np.arange(m) * 2 * np.pi / m, indexing="ij")
    V = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1).reshape(-1, 3)
    F = []
    for i in range(n):
        for j in range(m):
            a, b, c, d = i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            F += [(a, b, c), (a, c, d)]
    return V, np.array(F, dtype=np.int32)


V, F = torus()
p = ecmaps.parameterize(V, F, target_faces=64)
r = ecmaps.remesh(p, levels=2, smooth="limit")  # Loop limit: OpenSubdiv, vendored
assert len(r.faces) == 16 * len(p.base_faces), (len(r.faces), len(p.base_faces))
core = sys.modules["ecmaps._core"].__file__
for line in vendoring.check(core, DIR, before):
    print(line)
print("check_import: ok, CPython %d.%d, %d -> %d base faces -> %d remesh faces"
      % (sys.version_info[:2] + (len(F), len(p.base_faces), len(r.faces))))
