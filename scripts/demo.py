"""make demo: the main job on embedded defaults, results in out/.

A generated torus (the paper's Fig. 11), the bundled fandisk with its features
found by a 40 degree dihedral angle (Fig. 10), and an open mesh with a border,
each through the CLI: base domain (OBJ), map (npz), report (JSON), the base
edges drawn on the surface (OBJ lines), and a 3-level remesh (plain, and
Loop-smoothed for the torus and fandisk).
"""
import math
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "data")


def torus(around=48, tube=24, R=2.0, r=0.7):
    u = 2 * math.pi * np.arange(around)[:, None] / around
    v = 2 * math.pi * np.arange(tube)[None, :] / tube
    V = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u),
                  r * np.sin(v) + 0 * u], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(around), np.arange(tube), indexing="ij")
    a = i * tube + j
    b = ((i + 1) % around) * tube + j
    c = ((i + 1) % around) * tube + (j + 1) % tube
    d = i * tube + (j + 1) % tube
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return V, F


def run(out, name, mesh, *options, smooth="none"):
    tag = name if smooth == "none" else "%s_%s" % (name, smooth)
    cmd = [sys.executable, "-m", "ecmaps", mesh, *options,
           "--base-out", os.path.join(out, name + "_base.obj"),
           "--map-out", os.path.join(out, name + "_map.npz"),
           "--report", os.path.join(out, name + "_report.json"),
           "--curves-out", os.path.join(out, name + "_curves.obj"),
           "--levels", "3", "--smooth", smooth, "--remesh-out", os.path.join(out, tag + "_remesh.obj")]
    print("$ " + " ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, check=True)


def main(out):
    from ecmaps import meshio

    os.makedirs(out, exist_ok=True)
    V, F = torus()
    meshio.write_mesh(os.path.join(out, "torus.off"), V, F)
    for smooth in ("none", "limit"):
        run(out, "torus", os.path.join(out, "torus.off"), "--faces", "64", smooth=smooth)
        run(out, "fandisk", os.path.join(DATA, "fandisk.off"), "--ratio", "0.02", "--feature-angle", "40",
            smooth=smooth)
    run(out, "mesh_with_border", os.path.join(DATA, "mesh_with_border.off"), "--ratio", "0.05")
    print("demo: results written to %s/" % out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
