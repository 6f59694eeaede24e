"""Per-mesh figures of the parameterization: time, levels, base size and
quality, the smallest base each mesh reaches, and refusals, on the shared
meshes; plus the to_surface throughput from native/bench.

    PYTHONPATH=build .venv/bin/python scripts/bench_meshes.py [--update-docs]
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "build"))
sys.path.insert(0, os.path.dirname(__file__))

import ecmaps  # noqa: E402
from ecmaps import meshio  # noqa: E402
from bench_compare import machine, update_docs  # noqa: E402

MESHES = os.path.join(ROOT, "data")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args()
    lines = []
    for name, angle in (("fandisk", 40.0), ("elephant", None), ("knot1", None), ("cow", None),
                        ("mesh_with_border", None), ("blobby_3cc", None)):
        V, F = meshio.read_mesh(os.path.join(MESHES, name + ".off"))
        t = time.perf_counter()
        p = ecmaps.parameterize(V, F, ratio=0.03, feature_angle=angle)
        seconds = time.perf_counter() - t
        s, q, r = p.stats, p.stats["base_quality"], p.stats["refusals"]
        floor = ecmaps.parameterize(V, F, target_faces=0, feature_angle=angle).stats
        smallest = floor["base_faces"]
        # Why it stops there: the last level tried every remaining edge and refused them all.
        why = ", ".join("%s %d" % (k, v) for k, v in sorted(floor["levels"][-1]["refusals"].items(),
                                                              key=lambda kv: -kv[1]) if v)
        c = p.classification
        a, b = c["area_test"], c["backmap"]
        lines.append("| %s%s | %d | %d | %d | %d | %.2f | %.1f / %.1f | %d, %d, %d | %d (%.1f%%) | %s | %d / %d (%d) |" % (
            name, " (40 deg features)" if angle else "", len(F), s["target_faces"], s["base_faces"],
            s["num_levels"], seconds, q["min_angle_mean"], q["min_angle_p01"], r["topology"], r["flip_3d"],
            r["orientation"], smallest, 100.0 * smallest / len(F), why, a["agree"], a["new_base_vertices"],
            b["nearest"] + b["anywhere"]))
    out = subprocess.run([os.path.join(ROOT, "build", "ecmaps_bench"), "--benchmark_filter=BM_ToSurface(Lattice|/0)",
                          "--benchmark_repetitions=3", "--benchmark_format=json"], capture_output=True, text=True,
                         env=dict(os.environ, ECMAPS_BENCH_OFF=os.path.join(ROOT, "data", "fandisk.off")))
    runs = [b for b in json.loads(out.stdout)["benchmarks"] if b.get("run_type") == "iteration"]

    def rates(name):
        r = sorted(b["items_per_second"] / 1e6 for b in runs if b["name"] == name)
        return "%.2f / %.2f / %.2f" % (r[0], r[len(r) // 2], r[-1])

    report = ("Machine: %s. Date: %s.\nCommand: `PYTHONPATH=build .venv/bin/python scripts/bench_meshes.py "
              "--update-docs`\n\nParameterization at 3%% of the faces. *Area test*: the new base vertices "
              "that the paper's area test places where exact location does, and how many of them exact "
              "location found in a gap between images (placed at the nearest one). *Smallest base*: target 0, the "
              "floor; beside it, what the last level refused of every edge left (the topology: the link "
              "condition or a valence-3 neighbour; a collapsed triangle turning its normal by more than "
              "max_normal_turn; an original triangle whose image would fold):\n\n"
              "| mesh | faces | target | base faces | levels | time (s) | mean / 1st pct min angle | "
              "refused (topology, flip, orientation) | smallest base | refused at the smallest base | area test |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|\n%s\n\n"
              "`to_surface` throughput on a 1000-face base of fandisk refined by 3 Loop levels (828,544 faces), "
              "one core, 3 runs, million points per second (goal: 1), "
              "`build/ecmaps_bench --benchmark_filter=BM_ToSurface`:\n\n"
              "- every base face's level-5 lattice, face after face (how remeshing and transfer ask): %s\n"
              "- random parameter points (the worst case for the caches): %s\n"
              % (machine(), datetime.date.today().isoformat(), "\n".join(lines),
                 rates("BM_ToSurfaceLattice"), rates("BM_ToSurface/0")))
    print(report)
    if args.update_docs:
        update_docs("bench_meshes", report)


if __name__ == "__main__":
    main()
