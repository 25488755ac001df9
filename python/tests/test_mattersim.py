"""The drop-in MatterSim module (batch API): settings, scripted episodes against the C++
simulator (`justask sim`), exceptions, buffers, and rendering against `justask render`."""

import json
import math
import os

import numpy as np
import pytest

import MatterSim
from conftest import run_justask, start_viewpoint


def make_sim(connectivity, discretized, batch=1, rendering=False, dataset=None, depth=False,
             width=640, height=480):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(connectivity)
    if dataset:
        sim.setDatasetPath(dataset)
    sim.setCameraResolution(width, height)
    sim.setCameraVFOV(math.radians(60))
    sim.setDiscretizedViewingAngles(discretized)
    sim.setRenderingEnabled(rendering)
    sim.setDepthEnabled(depth)
    sim.setBatchSize(batch)
    sim.initialize()
    return sim


def state_record(s):
    return {
        "scan": s.scanId, "viewpoint": s.location.viewpointId, "heading": s.heading,
        "elevation": s.elevation, "viewIndex": s.viewIndex, "step": s.step,
        "navigable": [{"id": l.viewpointId, "rel_heading": l.rel_heading,
                       "rel_elevation": l.rel_elevation, "rel_distance": l.rel_distance}
                      for l in s.navigableLocations],
    }


def assert_same_state(ours, cpp):
    for key in ("scan", "viewpoint", "viewIndex", "step"):
        assert ours[key] == cpp[key], key
    for key in ("heading", "elevation"):
        assert ours[key] == pytest.approx(cpp[key], abs=1e-9), key
    assert [n["id"] for n in ours["navigable"]] == [n["id"] for n in cpp["navigable"]]
    for a, b in zip(ours["navigable"], cpp["navigable"]):
        for key in ("rel_heading", "rel_elevation", "rel_distance"):
            assert a[key] == pytest.approx(b[key], abs=1e-9), key


@pytest.mark.parametrize("discretized", [False, True])
def test_scripted_episodes_match_the_cpp_simulator(connectivity, scans, graph, justask_binary,
                                                   tmp_path, discretized):
    sim = make_sim(connectivity, discretized)
    start = start_viewpoint(graph)
    script, ours = [], []
    for episode in range(3):
        heading, elevation = 0.3 + 1.1 * episode, -0.2 + 0.25 * episode
        sim.newEpisode([graph.scan], [start], [heading], [elevation])
        ours.append(state_record(sim.getState()[0]))
        actions = []
        for step in range(12):
            s = sim.getState()[0]
            index = (step + episode) % len(s.navigableLocations)
            dh = [0.0, 0.5, -0.7, 1.0][step % 4]
            de = [0.1, 0.0, -0.3][step % 3]
            sim.makeAction([index], [dh], [de])
            actions.append({"index": index, "heading": dh, "elevation": de})
            ours.append(state_record(sim.getState()[0]))
        script.append({"mode": "discrete" if discretized else "continuous", "scan": graph.scan,
                       "viewpoint": start, "heading": heading, "elevation": elevation,
                       "actions": actions})
    path = tmp_path / "script.jsonl"
    path.write_text("".join(json.dumps(e) + "\n" for e in script))
    out = run_justask(justask_binary, "sim", "--graphs", connectivity, "--script", str(path),
                      "--width", "640", "--height", "480", "--vfov", repr(math.radians(60)))
    cpp = [json.loads(line) for line in out.splitlines() if line.strip()]
    assert len(cpp) == len(ours) == 3 * 13
    moved = 0
    for a, b in zip(ours, cpp):
        assert_same_state(a, b)
        moved += a["viewpoint"] != start
    assert moved > 0  # the script moved somewhere


def test_state_fields_and_location(connectivity, graph):
    sim = make_sim(connectivity, True)
    assert sim.getState()[0].location is None and sim.getState()[0].scanId == ""
    vp = start_viewpoint(graph)
    sim.newEpisode([graph.scan], [vp], [0], [math.radians(-30)])
    s = sim.getState()[0]
    assert (s.scanId, s.step, s.viewIndex) == (graph.scan, 0, 0)
    assert s.heading == 0 and s.elevation == pytest.approx(-math.pi / 6)
    loc = s.location
    assert loc.viewpointId == vp and loc.ix == graph.index(vp)
    x, y, z = graph.positions[loc.ix]
    assert (loc.x, loc.y, loc.z) == pytest.approx((x, y, z), abs=1e-5)
    assert (loc.rel_heading, loc.rel_elevation, loc.rel_distance) == (0, 0, 0)
    assert s.navigableLocations[0].viewpointId == vp
    # States are live, as the original's shared SimState: a held state shows the next step.
    held = sim.getState()[0]
    sim.makeAction([0], [1.0], [0])
    assert held.step == 1 and held.viewIndex == 1


def test_36_view_loop_of_the_feature_scripts(connectivity, graph):
    sim = make_sim(connectivity, True)
    vp = start_viewpoint(graph)
    for ix, s in views_36(sim, graph.scan, vp):  # asserts viewIndex == ix at each step
        assert s.heading == pytest.approx((ix % 12) * math.pi / 6)
        assert s.elevation == pytest.approx((ix // 12 - 1) * math.pi / 6)


def test_setters_after_initialize_are_ignored_except_the_camera(connectivity, graph):
    sim = make_sim(connectivity, False)
    sim.setDiscretizedViewingAngles(True)  # ignored
    sim.setBatchSize(4)                    # ignored
    vp = start_viewpoint(graph)
    sim.newEpisode([graph.scan], [vp], [0.1], [0.05])
    s = sim.getState()
    assert len(s) == 1 and s[0].heading == pytest.approx(0.1) and s[0].viewIndex == 0
    # Camera setters still act on the navigable filter: a wide camera sees at least as much.
    narrow = len(s[0].navigableLocations)
    sim.setCameraVFOV(math.radians(150))
    sim.makeAction([0], [0], [0])
    assert len(sim.getState()[0].navigableLocations) >= narrow
    assert sim.setElevationLimits(-0.5, 0.5) is True
    assert sim.setElevationLimits(0.1, 0.5) is False
    sim.makeAction([0], [0], [2.0])
    assert sim.getState()[0].elevation == pytest.approx(0.5)


def test_restricted_navigation_off_offers_every_neighbour(connectivity, graph):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(connectivity)
    sim.setRenderingEnabled(False)
    sim.setRestrictedNavigation(False)
    vp = start_viewpoint(graph)
    sim.newEpisode([graph.scan], [vp], [0], [0])  # initializes lazily
    ids = sorted(l.viewpointId for l in sim.getState()[0].navigableLocations[1:])
    assert ids == sorted(graph.neighbors(vp))


def test_any_sequence_and_ints_for_floats(connectivity, graph):
    sim = make_sim(connectivity, False, batch=2)
    vp = start_viewpoint(graph)
    sim.newEpisode((graph.scan, graph.scan), np.array([vp, vp]), (0, 1), np.zeros(2))
    sim.makeAction(np.array([0, 0]), [1, 0], (0, 0))
    states = sim.getState()
    assert [s.heading for s in states] == [pytest.approx(1.0), pytest.approx(1.0)]


def test_bad_input_raises_the_original_exceptions(connectivity, graph, tmp_path):
    sim = MatterSim.Simulator()
    with pytest.raises(RuntimeError, match="newEpisode must be called before makeAction"):
        sim.makeAction([0], [0], [0])
    sim = make_sim(connectivity, False)
    vp = start_viewpoint(graph)
    with pytest.raises(ValueError, match="Could not find viewpointId: nowhere"):
        sim.newEpisode([graph.scan], ["nowhere"], [0], [0])
    with pytest.raises(IndexError, match="no_such_scan"):
        sim.newEpisode(["no_such_scan"], [vp], [0], [0])
    with pytest.raises(ValueError, match="Invalid action index: 0 in environment 0 of 1"):
        sim.makeAction([0], [0], [0])  # no episode yet: nothing is navigable
    sim.newEpisode([graph.scan], [vp], [0], [0])
    n = len(sim.getState()[0].navigableLocations)
    with pytest.raises(ValueError, match="Invalid action index: %d in environment 0 of 1" % (n + 3)):
        sim.makeAction([n + 3], [0], [0])
    with pytest.raises(TypeError):
        sim.makeAction([-1], [0], [0])
    with pytest.raises(TypeError):
        sim.makeAction([0], ["left"], [0])
    with pytest.raises(IndexError):
        sim.makeAction([], [], [])
    assert sim.getState()[0].step == 0  # nothing moved
    bad = MatterSim.Simulator()
    bad.setNavGraphPath(str(tmp_path / "missing"))
    bad.setRenderingEnabled(False)
    with pytest.raises(ValueError, match="scans.txt"):
        bad.newEpisode([graph.scan], [vp], [0], [0])


def test_random_episodes_follow_the_seed(connectivity, graph):
    def run(seed):
        sim = MatterSim.Simulator()
        sim.setNavGraphPath(connectivity)
        sim.setRenderingEnabled(False)
        sim.setSeed(seed)
        out = []
        for _ in range(5):
            sim.newRandomEpisode([graph.scan])
            s = sim.getState()[0]
            assert 0 <= s.heading < 2 * math.pi and s.elevation == 0
            assert graph.included[s.location.ix]
            out.append(s.location.viewpointId)
        return out
    assert run(3) == run(3)


def test_timing_info(connectivity, graph):
    sim = make_sim(connectivity, False)
    sim.newEpisode([graph.scan], [start_viewpoint(graph)], [0], [0])
    sim.resetTimers()
    assert "Rendered" in sim.timingInfo()
    sim.close()


# ---- rendering ---------------------------------------------------------------------------

def views_36(sim, scan, vp):
    """The 36-view loop of the feature scripts; yields (ix, state) after each step."""
    for ix in range(36):
        if ix == 0:
            sim.newEpisode([scan], [vp], [0], [math.radians(-30)])
        elif ix % 12 == 0:
            sim.makeAction([0], [1.0], [1.0])
        else:
            sim.makeAction([0], [1.0], [0])
        s = sim.getState()[0]
        assert s.viewIndex == ix
        yield ix, s


@pytest.fixture(scope="module")
def direct_views(dataset, connectivity, graph, justask_binary, tmp_path_factory):
    """`justask render` of the 36 views (and depth) at the start viewpoint, 160x120."""
    import justask
    vp = start_viewpoint(graph)
    out = str(tmp_path_factory.mktemp("direct"))
    run_justask(justask_binary, "render", "--scene",
                os.path.join(dataset, "scans", graph.scan, graph.scan + ".glb"), "--graph",
                os.path.join(connectivity, graph.scan + "_connectivity.json"), "--viewpoint", vp,
                "--width", "160", "--height", "120", "--depth", "--out", out)
    rgb = [justask.read_image(os.path.join(out, "%s_%d.png" % (vp, i))) for i in range(36)]
    return vp, out, rgb


def test_mesh_rendering_matches_justask_render(dataset, connectivity, graph, direct_views):
    vp, _, rgb = direct_views
    sim = make_sim(connectivity, True, rendering=True, dataset=dataset, depth=True,
                   width=160, height=120)
    first = None
    for ix, s in views_36(sim, graph.scan, vp):
        img = np.array(s.rgb, copy=False)
        assert img.shape == (120, 160, 3) and img.dtype == np.uint8
        if first is None:
            first = img  # a view of the simulator's buffer: later renders overwrite it
            first_copy = img.copy()
        # BGR; the same renderer as `justask render` (last-bit angle differences aside).
        diff = np.abs(img[:, :, ::-1].astype(int) - rgb[ix].astype(int))
        assert diff.mean() < 0.5 and (diff > 8).mean() < 0.01, (ix, diff.mean())
        depth = np.array(s.depth, copy=False)
        assert depth.shape == (120, 160, 1) and depth.dtype == np.uint16
    assert not np.array_equal(first, first_copy)


def test_skybox_rendering_matches_the_direct_render(dataset, connectivity, graph, direct_views,
                                                    justask_binary, tmp_path):
    vp, direct_dir, rgb = direct_views
    # `justask render --skybox` writes what the original simulator reads.
    sky_dir = tmp_path / "skybox" / graph.scan / "matterport_skybox_images"
    run_justask(justask_binary, "render", "--scene",
                os.path.join(dataset, "scans", graph.scan, graph.scan + ".glb"), "--graph",
                os.path.join(connectivity, graph.scan + "_connectivity.json"), "--viewpoint", vp,
                "--skybox", "--width", "512", "--depth", "--out", str(sky_dir))
    sim = make_sim(connectivity, True, rendering=True, dataset=str(tmp_path / "skybox"),
                   depth=True, width=160, height=120)
    import justask
    errors, depth_errors = [], []
    for ix, s in views_36(sim, graph.scan, vp):
        img = np.array(s.rgb, copy=False)[:, :, ::-1].astype(float)
        errors.append(np.abs(img - rgb[ix]).mean())
        # Depth: z-depth in 0.25 mm units against the direct render's millimetre PNG.
        ours = np.array(s.depth, copy=False)[:, :, 0].astype(float) / 4000.0
        direct = justask.read_depth(os.path.join(direct_dir, "%s_%d_depth.png" % (vp, ix)))
        both = (ours > 0) & (direct > 0)
        assert both.mean() > 0.9
        depth_errors.append(np.median(np.abs(ours[both] - direct[both])))
    assert max(errors) < 12.0, errors  # resampled through 512-pixel faces
    assert np.mean(errors) < 6.0, errors
    assert max(depth_errors) < 0.02, depth_errors  # metres


def test_readme_example_runs(dataset, tmp_path, monkeypatch):
    """The README's Python example, run as written on a procedural dataset."""
    readme = open(os.path.join(os.environ.get("JUSTASK_SOURCE_DIR", "."), "README.md")).read()
    section = readme.split("## Python", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    os.symlink(dataset, tmp_path / "ds")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    import justask
    img = justask.read_image(str(tmp_path / "view.png"))
    assert img.shape == (480, 640, 3) and img.std() > 1


def shared_connectivity():
    base = os.environ.get("JUSTASK_SHARED_DATA") or os.path.join(
        os.environ.get("JUSTASK_SOURCE_DIR", "."), "..", "shared", "data")
    return os.path.join(base, "matterport", "connectivity")


@pytest.mark.parametrize("discretized", [False, True])
def test_random_walks_on_the_matterport_graphs_match_the_cpp_simulator(justask_binary, tmp_path,
                                                                      discretized):
    """Batch 8 random walks over the 90 Matterport3D scans, against `justask sim`."""
    conn = shared_connectivity()
    if not os.path.exists(os.path.join(conn, "scans.txt")):
        pytest.skip("shared data not found at %s" % conn)
    import random
    rng = random.Random(11)
    with open(os.path.join(conn, "scans.txt")) as f:
        scans = [l.strip() for l in f if l.strip()]
    batch = 8
    sim = make_sim(conn, discretized, batch=batch)
    sim.setSeed(5)
    sim.newRandomEpisode(rng.sample(scans, batch))
    starts = [(s.scanId, s.location.viewpointId, s.heading, s.elevation) for s in sim.getState()]
    ours = [[state_record(s)] for s in sim.getState()]
    actions = [[] for _ in range(batch)]
    for _ in range(20):
        idx, dh, de = [], [], []
        for i, s in enumerate(sim.getState()):
            n = len(s.navigableLocations)
            idx.append(rng.randrange(n) if rng.random() < 0.6 else 0)
            dh.append(rng.uniform(-1, 1))
            de.append(rng.uniform(-0.5, 0.5))
            actions[i].append({"index": idx[-1], "heading": dh[-1], "elevation": de[-1]})
        sim.makeAction(idx, dh, de)
        for i, s in enumerate(sim.getState()):
            ours[i].append(state_record(s))
    script = [{"mode": "discrete" if discretized else "continuous", "scan": sc, "viewpoint": vp,
               "heading": h, "elevation": e, "actions": actions[i]}
              for i, (sc, vp, h, e) in enumerate(starts)]
    path = tmp_path / "script.jsonl"
    path.write_text("".join(json.dumps(e) + "\n" for e in script))
    out = run_justask(justask_binary, "sim", "--graphs", conn, "--script", str(path),
                      "--width", "640", "--height", "480", "--vfov", repr(math.radians(60)))
    cpp = [json.loads(line) for line in out.splitlines() if line.strip()]
    flat = [r for episode in ours for r in episode]
    assert len(cpp) == len(flat) == batch * 21
    for a, b in zip(flat, cpp):
        assert_same_state(a, b)
