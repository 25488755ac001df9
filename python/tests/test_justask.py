"""The justask package: graphs, rendering, features, procedural data and metrics."""

import json
import math
import os

import numpy as np
import pytest

import justask
from conftest import start_viewpoint


def test_graph(graph):
    n = len(graph)
    assert graph.positions.shape == (n, 3) and graph.poses.shape == (n, 4, 4)
    np.testing.assert_allclose(graph.poses[:, :3, 3], graph.positions)
    pairs, weights = graph.edges
    assert pairs.shape[1] == 2 and len(weights) == len(pairs) and (weights > 0).all()
    a, b = pairs[0]
    assert graph.distance(int(a), int(b)) == pytest.approx(weights[0])
    vp = start_viewpoint(graph)
    far = max((v for v, inc in zip(graph.viewpoint_ids, graph.included) if inc),
              key=lambda v: graph.distance(vp, v) if math.isfinite(graph.distance(vp, v)) else -1)
    path = graph.shortest_path(vp, far)
    assert path[0] == vp and path[-1] == far
    hops = sum(graph.distance(p, q) for p, q in zip(path, path[1:]))
    assert hops == pytest.approx(graph.distance(vp, far))
    d = graph.distances()
    assert d.shape == (n, n) and d[graph.index(vp), graph.index(far)] == pytest.approx(hops)
    nav = graph.navigable(vp, 0.0, 0.0)
    assert nav[0][0] == vp and nav[0][1:] == (0.0, 0.0, 0.0)
    with pytest.raises(KeyError, match="nowhere"):
        graph.index("nowhere")


def test_render_views_equirect_depth_semantics(dataset, graph):
    r = justask.Renderer()
    r.set_scene(os.path.join(dataset, "scans", graph.scan, graph.scan + ".glb"))
    p = graph.positions[graph.index(start_viewpoint(graph))]
    one = r.render(p, math.pi / 2, 0.0, width=64, height=48, depth=True, semantic=True)
    assert one["rgb"].shape == (48, 64, 3) and one["rgb"].dtype == np.uint8
    assert one["depth"].shape == (48, 64) and one["depth"].dtype == np.float32
    assert one["depth"].max() > 0.3  # metres: walls are around
    assert one["category"].shape == (48, 64) and one["category"].max() > 0
    assert justask.colorize_labels(one["category"]).shape == (48, 64, 3)
    views = r.render_views(p, width=32, height=24)
    assert views["rgb"].shape == (36, 24, 32, 3)
    # View 15 of the panorama is heading 90 degrees at the horizon.
    v15 = r.render(p, justask.view_heading(15), justask.view_elevation(15), width=32, height=24)
    np.testing.assert_array_equal(views["rgb"][15], v15["rgb"])
    eq = r.render_equirect(p, width=128, height=64, depth=True)
    assert eq["rgb"].shape == (64, 128, 3) and eq["depth"].shape == (64, 128)
    sky = r.render_skybox(graph.poses[graph.index(start_viewpoint(graph))], size=32)
    assert sky["rgb"].shape == (6, 32, 32, 3)


def test_feature_stores_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    feats = {"scanA_vp1": rng.random((36, 8), dtype=np.float32),
             ("scanB", "vp2"): rng.random((36, 8), dtype=np.float32)}
    for name in ("f.tsv", "f.h5"):
        path = str(tmp_path / name)
        justask.write_features(path, feats)
        back = justask.read_features(path)
        assert sorted(back) == ["scanA_vp1", "scanB_vp2"]
        np.testing.assert_array_equal(back["scanA_vp1"], feats["scanA_vp1"])
        np.testing.assert_array_equal(back["scanB_vp2"], feats[("scanB", "vp2")])
    with pytest.raises(ValueError):
        justask.write_features(str(tmp_path / "g.tsv"), {"a_b": np.zeros((35, 8), np.float32)})


def test_feature_extractor(dataset, graph):
    try:
        x = justask.FeatureExtractor(batch=4, threads=1)
    except OSError as e:
        pytest.skip("no default CNN: %s" % e)
    r = justask.Renderer()
    r.set_scene(os.path.join(dataset, "scans", graph.scan, graph.scan + ".glb"))
    views = r.render_views(graph.positions[0], width=64, height=48)["rgb"][:4]
    f = x.extract(views)
    assert f.shape == (4, x.dim) and f.dtype == np.float32 and np.isfinite(f).all()


def test_generate_house(tmp_path):
    out = str(tmp_path / "house.glb")
    h = justask.generate_house(seed=3, out=out, furnish=False)
    assert len(h["rooms"]) >= 6 and h["positions"].shape[1] == 3 and os.path.getsize(out) > 0
    assert h["triangles_index"].shape == (h["triangles"], 3)
    assert all(r["type"] and len(r["bounds"]) == 2 for r in h["rooms"])
    # The GLB read back: the same triangles, semantic ids per triangle.
    s = justask.load_scene(out)
    assert s["triangles"] == h["triangles"] and s["triangles_index"].max() < len(s["positions"])

    def areas(d):  # triangle areas by mpcat40 category (the loader may merge shared vertices)
        p = d["positions"][d["triangles_index"]]
        a = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        return np.bincount(d["category"], weights=a, minlength=41)

    assert s["category"].shape == (s["triangles"],) and s["category"].max() > 0
    np.testing.assert_allclose(areas(s), areas(h), rtol=1e-4, atol=1e-6)
    lo, hi = s["bounds"]
    assert all(a < b for a, b in zip(lo, hi))
    with pytest.raises(OSError, match="nowhere.glb"):
        justask.load_scene(str(tmp_path / "nowhere.glb"))


def test_evaluate_shortest_paths_succeed(dataset, connectivity):
    tasks = os.path.join(dataset, "tasks", "R2R_val_unseen.json")
    with open(tasks) as f:
        items = json.load(f)
    trajs = []
    for t in items:
        g = justask.load_graph(os.path.join(connectivity, t["scan"] + "_connectivity.json"))
        path = g.shortest_path(t["path"][0], t["path"][-1])
        for k in range(len(t["instructions"])):
            trajs.append({"instr_id": "%s_%d" % (t["path_id"], k),
                          "trajectory": [[v, 0.0, 0.0] for v in path]})
    summary, episodes = justask.evaluate(connectivity, tasks, trajs)
    assert summary["episodes"] == len(trajs) == len(episodes)
    assert summary["success_rate"] == 1.0 and summary["nav_error"] == 0.0
    assert summary["spl"] == pytest.approx(1.0) and summary["ndtw"] == pytest.approx(1.0)
    # Staying at the start fails wherever the goal is more than 3 m away.
    stay = [{"instr_id": t["instr_id"], "trajectory": t["trajectory"][:1]} for t in trajs]
    summary, _ = justask.evaluate(connectivity, tasks, stay)
    assert summary["success_rate"] < 1.0 and summary["trajectory_length"] == 0.0


def test_asking_snapshot_matches_justask_render(dataset, connectivity, graph, justask_binary, tmp_path):
    from conftest import run_justask
    vp = start_viewpoint(graph)
    mesh = os.path.join(dataset, "scans", graph.scan, graph.scan + ".glb")
    run_justask(justask_binary, "render", "--scene", mesh, "--graph",
                os.path.join(connectivity, graph.scan + "_connectivity.json"), "--viewpoint", vp,
                "--heading", "90", "--snapshot", "--backend", "embree", "--width", "160", "--height", "120",
                "--out", str(tmp_path))
    cli = justask.read_image(os.path.join(str(tmp_path), vp + "_snapshot.png"))
    r = justask.Renderer("embree")
    r.set_scene(mesh)
    snap = r.render_snapshot(graph, vp, math.radians(90), width=160, height=120)
    np.testing.assert_array_equal(snap["rgb"], cli)
    # Every candidate has a badge in the strip, numbered 1.. and naming a neighbour.
    labels = [m["label"] for m in snap["markers"]]
    assert labels == list(range(1, len(labels) + 1)) and len(labels) >= 1
    assert set(m["viewpoint"] for m in snap["markers"]) <= set(graph.neighbors(vp))
    h, w, _ = snap["rgb"].shape
    assert all(0 <= m["x"] < w and 0 <= m["y"] < h for m in snap["markers"])
    # The scene is kept: a plain render afterwards shows no markers.
    before = r.render(graph.positions[graph.index(vp)], math.radians(90), 0.0, width=160, height=120)["rgb"]
    r.set_scene(mesh)
    again = r.render(graph.positions[graph.index(vp)], math.radians(90), 0.0, width=160, height=120)["rgb"]
    np.testing.assert_array_equal(before, again)
    # Chosen candidates, the view kind; bad input names the value.
    one = r.render_snapshot(graph, vp, 0.0, candidates=[graph.neighbors(vp)[0]], kind="view",
                            width=160, height=120)
    assert one["rgb"].shape[1] == 160 and all(m["label"] == 1 for m in one["markers"])
    with pytest.raises(ValueError, match="sideways"):
        r.render_snapshot(graph, vp, 0.0, kind="sideways")
    with pytest.raises(KeyError, match="nowhere"):
        r.render_snapshot(graph, vp, 0.0, candidates=["nowhere"])
