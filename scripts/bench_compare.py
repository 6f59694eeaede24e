"""Benchmark: EC-MAPS parameterize vs Blender's Decimate (COLLAPSE) vs
meshoptimizer's meshopt_simplify, on fandisk refined by 3 Loop levels
(828,544 faces) down to 1000 faces, in one run. Each tool runs in its own
process so that its peak resident memory can be read (wait4). EC-MAPS and
Decimate run --runs times, taking turns (this machine's speed drifts by up
to 1.5x within an hour, and a turn-taking run sees the same drift for both);
the table gives each one's median, and the ratio per turn.

    PYTHONPATH=build .venv/bin/python scripts/bench_compare.py [--runs N] [--update-docs]

Writes a table to stdout and, with --update-docs, into docs/BENCHMARKS.md.
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
TARGET = 1000

# Inside Blender: a mesh object from numpy arrays, in bulk (foreach_set).
BLENDER_MAKE_MESH = r'''
import sys, time, json
import numpy as np
import bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
def make(name, V, F):
    me = bpy.data.meshes.new(name)
    me.vertices.add(len(V)); me.vertices.foreach_set("co", V.astype(np.float32).ravel())
    me.loops.add(3 * len(F)); me.loops.foreach_set("vertex_index", F.astype(np.int32).ravel())
    me.polygons.add(len(F))
    me.polygons.foreach_set("loop_start", np.arange(0, 3 * len(F), 3, dtype=np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(F), 3, dtype=np.int32))
    me.update(); me.validate()
    ob = bpy.data.objects.new(name, me); bpy.context.scene.collection.objects.link(ob)
    return ob
'''

BLENDER_SCRIPT = BLENDER_MAKE_MESH + r'''
V = np.load(sys.argv[-3]); F = np.load(sys.argv[-2]); target = int(sys.argv[-1])
ob = make("bench", V, F)
bpy.context.view_layer.objects.active = ob
mod = ob.modifiers.new("dec", "DECIMATE")
mod.decimate_type = "COLLAPSE"
mod.ratio = target / len(F)
t = time.perf_counter()
bpy.ops.object.modifier_apply(modifier=mod.name)
seconds = time.perf_counter() - t
print("BENCH " + json.dumps({"seconds": seconds, "faces": len(ob.data.polygons)}))
'''

ECMAPS_SCRIPT = r'''
import sys, time, json
import numpy as np
import ecmaps
V = np.load(sys.argv[1]); F = np.load(sys.argv[2])
t = time.perf_counter()
p = ecmaps.parameterize(V, F, target_faces=int(sys.argv[3]))
seconds = time.perf_counter() - t
phases = {}
for level in p.stats["levels"]:
    for name, t in level["phase_seconds"].items():
        phases[name] = phases.get(name, 0.0) + t
print("BENCH " + json.dumps({"seconds": seconds, "faces": int(len(p.base_faces)),
                             "levels": p.stats["num_levels"], "stage_seconds": p.stats["seconds"],
                             "phase_seconds": phases, "inverted_images": p.stats["inverted_images"]}))
'''


def measured(cmd, env=None):
    """Runs cmd; returns (its stdout, its own peak RSS in MB) read with wait4."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, stdout=out, stderr=err, env=env, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        stdout, stderr = out.read(), err.read()
    if proc.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s\n%s" % (cmd[0], proc.returncode, stdout[-2000:], stderr[-2000:]))
    return stdout, usage.ru_maxrss / 1024.0


def bench_line(out):
    for line in out.splitlines():
        if line.startswith("BENCH "):
            return json.loads(line[6:])
    raise RuntimeError("no BENCH line in output:\n" + out[-2000:])


def machine():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    return "%s, %d cores, %.0f GB, %s" % (model, os.cpu_count(), mem, platform.platform())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--update-docs", action="store_true")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--runs", type=int, default=3, help="turns of EC-MAPS and Decimate (default 3)")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(ROOT, "build"))
    from ecmaps import _core, meshio

    V, F = meshio.read_mesh(os.path.join(ROOT, "data", "fandisk.off"))
    RV, RF = _core.loop_subdivide(V, F.astype(np.int32), 3)
    tmp = tempfile.mkdtemp(prefix="ecmaps-bench-")
    vpath, fpath = os.path.join(tmp, "V.npy"), os.path.join(tmp, "F.npy")
    np.save(vpath, RV)
    np.save(fpath, RF)
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "build"))
    rows = {}
    script = os.path.join(tmp, "decimate.py")
    open(script, "w").write(BLENDER_SCRIPT)
    decimate_name = "Blender %s Decimate (COLLAPSE)" % blender_version(args.blender)
    ec_runs, decimate_runs = [], []
    for _ in range(max(1, args.runs)):
        out, rss = measured([sys.executable, "-c", ECMAPS_SCRIPT, vpath, fpath, str(TARGET)], env)
        ec_runs.append(dict(bench_line(out), rss=rss))
        out, rss = measured([args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
                             "--", vpath, fpath, str(TARGET)])
        decimate_runs.append(dict(bench_line(out), rss=rss))
    rows["EC-MAPS parameterize"] = median_run(ec_runs)

    bench = os.path.join(ROOT, "build", "ecmaps_bench")
    out, rss = measured([bench, "--benchmark_filter=BM_MeshoptSimplify", "--benchmark_format=json"],
                        dict(env, ECMAPS_BENCH_OFF=os.path.join(ROOT, "data", "fandisk.off")))
    b = json.loads(out)["benchmarks"][0]
    rows["meshoptimizer meshopt_simplify"] = {"seconds": b["real_time"] / 1000.0, "faces": int(b["base_faces"]),
                                              "rss": rss}

    rows[decimate_name] = median_run(decimate_runs)

    decimate = rows[decimate_name]["seconds"]
    lines = [
        "| tool | faces out | time (s), median | range (s) | x Blender Decimate | peak RSS (MB) |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in rows.items():
        lines.append("| %s | %d | %.2f | %s | %.2f | %.0f |" % (name, r["faces"], r["seconds"], r.get("range", "-"),
                                                                r["seconds"] / decimate, r["rss"]))
    ec = rows["EC-MAPS parameterize"]
    text = "\n".join(lines)
    stages = ", ".join("%s %.2f s" % kv for kv in ec["stage_seconds"].items())
    phases = ", ".join("%s %.2f s" % kv for kv in ec["phase_seconds"].items())
    turns = ", ".join("%.2f" % (e["seconds"] / d["seconds"]) for e, d in zip(ec_runs, decimate_runs))
    report = (
        "Input: fandisk refined by 3 Loop levels (OpenSubdiv), %d faces, target %d faces.\n"
        "Machine: %s. Date: %s.\n"
        "Command: `PYTHONPATH=build .venv/bin/python scripts/bench_compare.py --update-docs` (%d turns of\n"
        "EC-MAPS and Decimate; meshoptimizer once, timed by Google Benchmark)\n\n%s\n\n"
        "EC-MAPS / Decimate per turn: %s.\n"
        "EC-MAPS stages (the median run): %s; %d levels; %d inverted images. The hierarchy's phases, summed\n"
        "over its levels (`stats[\"levels\"][i][\"phase_seconds\"]`): %s. Peak RSS (the largest of the\n"
        "runs) includes the Python interpreter and numpy for EC-MAPS, and all of Blender for Decimate.\n"
        % (len(RF), TARGET, machine(), datetime.date.today().isoformat(), len(ec_runs), text, turns, stages,
           ec["levels"], ec["inverted_images"], phases))
    print(report)
    if args.update_docs:
        update_docs("bench_compare", report)


def median_run(runs):
    """The run of median time, with the range of times and the largest peak RSS over all runs."""
    ordered = sorted(runs, key=lambda r: r["seconds"])
    out = dict(ordered[(len(ordered) - 1) // 2])
    out["rss"] = max(r["rss"] for r in runs)
    if len(runs) > 1:
        out["range"] = "%.2f-%.2f" % (ordered[0]["seconds"], ordered[-1]["seconds"])
    return out


def blender_version(blender):
    try:
        out = subprocess.run([blender, "--version"], capture_output=True, text=True).stdout
        return out.split()[1]
    except (OSError, IndexError):
        return "?"


def update_docs(key, report):
    path = os.path.join(ROOT, "docs", "BENCHMARKS.md")
    begin, end = "<!-- %s:begin -->" % key, "<!-- %s:end -->" % key
    text = open(path).read() if os.path.exists(path) else "# Benchmarks\n"
    block = "%s\n%s\n%s" % (begin, report.strip(), end)
    if begin in text:
        text = text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    open(path, "w").write(text)


if __name__ == "__main__":
    main()
