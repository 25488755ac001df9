"""The v0.1 single-agent API (python/v01 on PYTHONPATH): what EnvDrop and Recurrent-VLN-BERT
call, including the 36-view loop of their candidate code and `location.point`."""

import math

import numpy as np
import pytest

import MatterSim
from conftest import start_viewpoint


def make_sim(connectivity, rendering=False, dataset=None):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(connectivity)
    if dataset:
        sim.setDatasetPath(dataset)
    sim.setRenderingEnabled(rendering)
    sim.setDiscretizedViewingAngles(True)
    sim.setCameraResolution(64, 48)
    sim.setCameraVFOV(math.radians(60))
    sim.init()
    return sim


def test_is_the_v01_api():
    sim = MatterSim.Simulator()
    assert hasattr(sim, "init") and not hasattr(sim, "setBatchSize")


def test_candidate_loop_and_point(connectivity, graph):
    sim = make_sim(connectivity)
    vp = start_viewpoint(graph)
    seen = set()
    for ix in range(36):
        if ix == 0:
            sim.newEpisode(graph.scan, vp, 0, math.radians(-30))
        elif ix % 12 == 0:
            sim.makeAction(0, 1.0, 1.0)
        else:
            sim.makeAction(0, 1.0, 0)
        state = sim.getState()
        assert state.viewIndex == ix and state.scanId == graph.scan
        assert state.rgb is None
        for loc in state.navigableLocations[1:]:
            seen.add(loc.viewpointId)
            assert len(loc.point) == 3
    assert seen == set(graph.neighbors(vp))
    p = sim.getState().location.point
    assert p == pytest.approx(tuple(graph.positions[graph.index(vp)]), abs=1e-5)


def test_states_are_copies_and_rgb_is_an_array(dataset, connectivity, graph):
    sim = make_sim(connectivity, rendering=True, dataset=dataset)
    vp = start_viewpoint(graph)
    sim.newEpisode(graph.scan, vp, 0, 0)
    before = sim.getState()
    sim.makeAction(0, 1.0, 0)
    after = sim.getState()
    assert before.step == 0 and after.step == 1
    assert isinstance(before.rgb, np.ndarray) and before.rgb.shape == (48, 64, 3)
    assert not np.array_equal(before.rgb, after.rgb)


def test_errors(connectivity, graph):
    sim = make_sim(connectivity)
    with pytest.raises(ValueError, match="nowhere"):
        sim.newEpisode(graph.scan, "nowhere", 0, 0)
    sim.newEpisode(graph.scan, start_viewpoint(graph), 0, 0)
    with pytest.raises(ValueError, match="Invalid action index: 99"):
        sim.makeAction(99, 0, 0)
    with pytest.raises(ValueError, match="Invalid action index: -1"):
        sim.makeAction(-1, 0, 0)  # v0.1's index was signed
