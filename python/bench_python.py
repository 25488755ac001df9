#!/usr/bin/env python3
"""The Python benchmark of docs/PYTHON.md: MatterSim's batch step loop from Python (rendering
off) beside the C++ simulator (`justask bench sim`), skybox rendering at 640x480 and mesh
rendering through MatterSim against the renderer's own C++ time, all in this process where
possible.

    PYTHONPATH=build/python /usr/bin/python3 python/bench_python.py [--graphs DIR] [--json OUT]

--graphs defaults to ../shared/data/matterport/connectivity when present (the step loop is
then measured on the 90 Matterport3D graphs, like `make bench`), else a procedural dataset.
"""

import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# The built modules (PYTHONPATH), not the package's sources beside this script.
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != HERE]

import MatterSim  # noqa: E402
import justask  # noqa: E402


def scan_list(connectivity):
    with open(os.path.join(connectivity, "scans.txt")) as f:
        return [l.strip() for l in f if l.strip()]


def step_loop(connectivity, batch, seconds, read_navigable):
    """Steps per second per episode: makeAction + getState (a random agent when
    read_navigable: it reads each state's navigable list to pick a move, as `justask bench sim`)."""
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(connectivity)
    sim.setRenderingEnabled(False)
    sim.setDiscretizedViewingAngles(True)
    sim.setCameraResolution(640, 480)
    sim.setCameraVFOV(math.radians(60))
    sim.setBatchSize(batch)
    sim.initialize()
    scans = scan_list(connectivity)
    sim.newRandomEpisode([scans[i % len(scans)] for i in range(batch)])
    rng = random.Random(1)
    zeros, ones = [0] * batch, [1.0] * batch
    idx, dh = [0] * batch, [1.0] * batch
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(256):
            states = sim.getState()
            if read_navigable:
                for i, s in enumerate(states):
                    nav = len(s.navigableLocations)
                    if nav > 1 and rng.random() < 0.5:
                        idx[i], dh[i] = rng.randrange(1, nav), 0.0
                    else:
                        idx[i], dh[i] = 0, 1.0
                sim.makeAction(idx, dh, zeros)
            else:
                sim.makeAction(zeros, ones, zeros)
            steps += batch
    return steps / (time.perf_counter() - t0)


def cpp_steps(binary, connectivity):
    out = tempfile.mktemp(suffix=".json")
    subprocess.run([binary, "bench", "sim", "--graphs", connectivity, "--seconds", "1", "--json", out],
                   check=True, capture_output=True)
    with open(out) as f:
        report = json.load(f)
    os.unlink(out)
    return {r["name"]: r["value"] for r in report.get("results", report.get("figures", []))}


def render_loop(connectivity, dataset, scan, vp, seconds, width=640, height=480, cores=None):
    """Frames per second of the 36-view loop with rendering on (wall clock), frames per second
    of the render calls alone, and frames per CPU second of this process. `cores`: run on
    these cores only (the skybox sampler then uses as many threads)."""
    saved = os.sched_getaffinity(0)
    if cores:
        os.sched_setaffinity(0, cores)
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(connectivity)
    sim.setDatasetPath(dataset)
    sim.setDiscretizedViewingAngles(True)
    sim.setCameraResolution(width, height)
    sim.setCameraVFOV(math.radians(60))
    sim.initialize()
    sim.newEpisode([scan], [vp], [0], [math.radians(-30)])  # loads textures / the scene
    sim.resetTimers()
    frames, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds:
        for ix in range(1, 37):
            sim.makeAction([0], [1.0], [1.0 if ix % 12 == 0 else 0.0])
            np.asarray(sim.getState()[0].rgb)
            frames += 1
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    os.sched_setaffinity(0, saved)
    info = sim.timingInfo()
    render_ms = float(info.split("\tRendering: ")[1].split(" ms")[0])
    return frames / wall, frames / (render_ms / 1000.0), frames / cpu


def main():
    ap = argparse.ArgumentParser()
    shared = os.path.join(ROOT, "..", "shared", "data", "matterport", "connectivity")
    ap.add_argument("--graphs", default=shared if os.path.isdir(shared) else "")
    ap.add_argument("--justask", default=os.path.join(ROOT, "build", "app", "justask"))
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--json", default="")
    a = ap.parse_args()

    work = tempfile.mkdtemp(prefix="justask-pybench-")
    data = os.path.join(work, "dataset")
    justask.generate_dataset(data, houses=3, unseen=2, paths=2, seed=1)
    proc_conn = os.path.join(data, "connectivity")
    graphs = a.graphs or proc_conn
    rows = []

    def add(name, value, unit, note):
        rows.append({"name": name, "value": value, "unit": unit, "note": note})
        print("%-44s %12.1f %-10s %s" % (name, value, unit, note), flush=True)

    for batch in (1, 64):
        add("python steps/s batch %d" % batch, step_loop(graphs, batch, a.seconds, False), "steps/s",
            "makeAction + getState, rendering off")
        add("python agent steps/s batch %d" % batch, step_loop(graphs, batch, a.seconds, True), "steps/s",
            "+ reading navigableLocations to pick a random move")
    if os.path.exists(a.justask):
        try:
            cpp = cpp_steps(a.justask, graphs)
            for k in ("steps/s batch 1", "steps/s batch 64"):
                if k in cpp:
                    add("C++ " + k, cpp[k], "steps/s", "justask bench sim (random agent, in C++)")
        except (subprocess.CalledProcessError, KeyError, ValueError) as e:
            print("justask bench sim failed: %s" % e, file=sys.stderr)

    # Rendering: a procedural house's viewpoint, from its mesh and from its exported skybox.
    scan = scan_list(proc_conn)[0]
    g = justask.load_graph(os.path.join(proc_conn, scan + "_connectivity.json"))
    vp = [v for v, inc in zip(g.viewpoint_ids, g.included) if inc][0]
    if os.path.exists(a.justask):
        sky = os.path.join(work, "skybox")
        subprocess.run([a.justask, "render", "--scene", os.path.join(data, "scans", scan, scan + ".glb"),
                        "--graph", os.path.join(proc_conn, scan + "_connectivity.json"), "--viewpoint", vp,
                        "--skybox", "--out", os.path.join(sky, scan, "matterport_skybox_images")],
                       check=True, capture_output=True)
        fps, cpp_fps, _ = render_loop(proc_conn, sky, scan, vp, a.seconds)
        add("skybox 640x480 frames/s (python loop)", fps, "frames/s",
            "MatterSim (one thread), 512-pixel _skybox_small faces")
        add("skybox 640x480 frames/s (C++ render)", cpp_fps, "frames/s", "the render calls alone")
        fps, _, per_cpu = render_loop(proc_conn, sky, scan, vp, a.seconds, cores={min(os.sched_getaffinity(0))})
        add("skybox 640x480 frames per CPU second", per_cpu, "frames/s", "pinned to one core; load-independent")
    fps, cpp_fps, _ = render_loop(proc_conn, data, scan, vp, a.seconds)
    add("mesh 640x480 frames/s (python loop)", fps, "frames/s", "MatterSim on the house's GLB")
    add("mesh 640x480 frames/s (C++ renderer)", cpp_fps, "frames/s", "renderer->render alone, same frames")
    r = justask.Renderer()
    add("renderer", 0, "", r.description)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"graphs": graphs, "results": rows}, f, indent=1)


if __name__ == "__main__":
    main()
