"""Renders the README pictures into docs/ with matplotlib (no Blender needed):
an original mesh beside its EC-MAPS base domain.

    PYTHONPATH=build .venv/bin/python scripts/render_docs.py
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def shade(V, F, light=(0.4, -0.5, 0.75)):
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None] + 1e-300
    light = np.asarray(light) / np.linalg.norm(light)
    return 0.35 + 0.6 * np.clip(n @ light, 0, 1)


def draw(ax, V, F, color, edges=None, title="", view=(25, -60), width=0.4):
    tri = V[F]
    k = shade(V, F)[:, None]
    rgb = np.clip(np.asarray(color)[None, :] * k, 0, 1)
    ax.add_collection3d(Poly3DCollection(tri, facecolors=rgb, edgecolors=edges or "none",
                                         linewidths=width if edges else 0))
    lo, hi = V.min(axis=0), V.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r), ax.set_ylim(c[1] - r, c[1] + r), ax.set_zlim(c[2] - r, c[2] + r)
    ax.view_init(*view)
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)


def base_domain_figure(name, mesh, out, view, **options):
    import ecmaps
    from ecmaps import meshio

    V, F = meshio.read_mesh(mesh)
    p = ecmaps.parameterize(V, F, **options)
    fig = plt.figure(figsize=(10, 5), dpi=110)
    draw(fig.add_subplot(1, 2, 1, projection="3d"), V, F, (0.8, 0.8, 0.85),
         title="%s: %d faces" % (name, len(F)), view=view)
    draw(fig.add_subplot(1, 2, 2, projection="3d"), p.base_vertices, p.base_faces, (0.95, 0.75, 0.45),
         edges="k", title="EC-MAPS base domain: %d faces, %d levels, mean min angle %.0f°" % (
             len(p.base_faces), p.stats["num_levels"], p.stats["base_quality"]["min_angle_mean"]), view=view)
    fig.subplots_adjust(0, 0, 1, 0.93, 0.0, 0.0)
    fig.savefig(out)
    plt.close(fig)
    print("wrote", out)


def patch_figure(name, mesh, out, view, **options):
    """The original coloured by patch_of_face, with the base edges drawn on it (paper Fig. 9)."""
    import ecmaps
    from ecmaps import meshio
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    V, F = meshio.read_mesh(mesh)
    p = ecmaps.parameterize(V, F, **options)
    patch = p.patch_of_face
    rng = np.random.default_rng(3)
    palette = rng.uniform(0.35, 0.95, size=(len(p.base_faces), 3))
    fig = plt.figure(figsize=(6, 5), dpi=110)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    k = shade(V, F)[:, None]
    ax.add_collection3d(Poly3DCollection(V[F], facecolors=np.clip(palette[patch] * k, 0, 1), edgecolors="none"))
    segments = [np.stack([l[:-1], l[1:]], axis=1) for l in p.base_edge_curves()]
    ax.add_collection3d(Line3DCollection(np.concatenate(segments), colors="k", linewidths=0.8))
    lo, hi = V.min(axis=0), V.max(axis=0)
    c, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(c[0] - r, c[0] + r), ax.set_ylim(c[1] - r, c[1] + r), ax.set_zlim(c[2] - r, c[2] + r)
    ax.view_init(*view)
    ax.set_axis_off()
    ax.set_title("%s: %d patches (patch_of_face) and the base edges on the surface" % (name, len(p.base_faces)),
                 fontsize=9)
    fig.subplots_adjust(0, 0, 1, 0.95)
    fig.savefig(out)
    plt.close(fig)
    print("wrote", out)


def remesh_figure(out):
    """The paper's Fig. 11: a torus, 3 and 4 levels of 1:4, plain and Loop-smoothed."""
    import ecmaps

    sys.path.insert(0, os.path.dirname(__file__))
    from demo import torus

    V, F = torus(48, 24)
    p = ecmaps.parameterize(V, F, target_faces=64)
    fig = plt.figure(figsize=(10, 8), dpi=100)
    panels = [(2, "none"), (3, "none"), (2, "limit"), (3, "limit")]
    for i, (levels, smooth) in enumerate(panels):
        r = ecmaps.remesh(p, levels=levels, smooth=smooth)
        draw(fig.add_subplot(2, 2, i + 1, projection="3d"), r.vertices, r.faces, (0.75, 0.8, 0.95), edges="k",
             title="%d x 1:4%s (%d faces)" % (levels, ", Loop limit" if smooth == "limit" else "", len(r.faces)),
             view=(45, -60), width=0.15)
    fig.subplots_adjust(0, 0, 1, 0.95, 0.0, 0.05)
    fig.savefig(out)
    plt.close(fig)
    print("wrote", out)


def main():
    sys.path.insert(0, os.path.join(ROOT, "build"))
    docs = os.path.join(ROOT, "docs")
    os.makedirs(docs, exist_ok=True)
    base_domain_figure("fandisk", os.path.join(ROOT, "data", "fandisk.off"),
                       os.path.join(docs, "base_domain_fandisk.png"), (30, -50), ratio=0.02, feature_angle=40)
    remesh_figure(os.path.join(docs, "remesh_torus.png"))
    patch_figure("fandisk", os.path.join(ROOT, "data", "fandisk.off"), os.path.join(docs, "patches_fandisk.png"),
                 (30, -50), ratio=0.02, feature_angle=40)


if __name__ == "__main__":
    main()
