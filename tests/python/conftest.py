"""Shared fixtures: the real meshes of data/ (shipped in the repository) and small generated ones."""
import math
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
MESHES = os.path.join(ROOT, "data")
sys.path.insert(0, HERE)

import ecmaps  # noqa: E402
from ecmaps import meshio  # noqa: E402

# name -> (targets as fractions of the faces, feature angle). Without any
# target, elephant (genus 3) and cow (thin legs and horns) stop near 2.5% and
# knot1 (a thin tube) at 1.4%: below that every remaining collapse breaks the
# link condition, flips a face or folds the map (docs/BENCHMARKS.md). Their
# low targets are set above those floors.
SHARED = {
    "fandisk": ((0.01, 0.05), 40.0),
    "elephant": ((0.03, 0.05), None),
    "knot1": ((0.015, 0.05), None),
    "cow": ((0.03, 0.05), None),
    "mesh_with_border": ((0.01, 0.05), None),
    "blobby_3cc": ((0.01, 0.05), None),
}


def load_shared(name):
    path = os.path.join(MESHES, name + ".off")
    assert os.path.isfile(path), "test mesh missing from the repository: %s" % path
    return meshio.read_mesh(path)


@pytest.fixture(scope="session")
def shared_meshes():
    return {name: load_shared(name) for name in SHARED}


def torus(around=24, tube=12, R=2.0, r=0.7):
    V, F = [], []
    for i in range(around):
        for j in range(tube):
            u, v = 2 * math.pi * i / around, 2 * math.pi * j / tube
            V.append(((R + r * math.cos(v)) * math.cos(u), (R + r * math.cos(v)) * math.sin(u), r * math.sin(v)))
    idx = lambda i, j: (i % around) * tube + (j % tube)  # noqa: E731
    for i in range(around):
        for j in range(tube):
            F.append((idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)))
            F.append((idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)))
    return np.array(V, dtype=np.float64), np.array(F, dtype=np.int32)


def octahedron():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
                 dtype=np.int32)
    return V, F


def run_cli(*args):
    """python3 -m ecmaps with these arguments: (exit code, stderr)."""
    import subprocess

    r = subprocess.run([sys.executable, "-m", "ecmaps", *map(str, args)], capture_output=True, text=True,
                       env=dict(os.environ))
    return r.returncode, r.stderr
