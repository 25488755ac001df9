"""Shared fixtures: a tiny procedural dataset (3 houses, made once per session with the
justask package) and the `justask` program (JUSTASK_BINARY, set by ctest; tests that need it
skip without it)."""

import json
import os
import shutil
import subprocess

import pytest


@pytest.fixture(scope="session")
def dataset(tmp_path_factory):
    import justask
    out = str(tmp_path_factory.mktemp("dataset"))
    justask.generate_dataset(out, houses=3, unseen=2, paths=4, seed=7, threads=2)
    return out


@pytest.fixture(scope="session")
def connectivity(dataset):
    return os.path.join(dataset, "connectivity")


@pytest.fixture(scope="session")
def scans(connectivity):
    with open(os.path.join(connectivity, "scans.txt")) as f:
        return [line.strip() for line in f if line.strip()]


@pytest.fixture(scope="session")
def graph(connectivity, scans):
    import justask
    return justask.load_graph(os.path.join(connectivity, scans[0] + "_connectivity.json"))


@pytest.fixture(scope="session")
def justask_binary():
    path = os.environ.get("JUSTASK_BINARY", "")
    if not path or not os.path.exists(path):
        pytest.skip("the justask program is not built (JUSTASK_BINARY unset)")
    return path


def run_justask(binary, *args, stdin=None):
    return subprocess.run([binary, *args], check=True, capture_output=True, text=True, input=stdin).stdout


def start_viewpoint(graph):
    """An included viewpoint with at least two graph neighbours."""
    for vp, inc in zip(graph.viewpoint_ids, graph.included):
        if inc and len(graph.neighbors(vp)) >= 2:
            return vp
    raise AssertionError("no viewpoint with two neighbours")
