"""justask from Python: graphs, rendering, features, procedural data and metrics.

Frames and units (docs/CONVENTIONS.md): world z-up, metres; heading in radians clockwise
from world +y (pi/2 looks along +x); elevation in radians, up positive. Images are numpy
arrays, rows top to bottom: RGB (H, W, 3) uint8 in R, G, B order (MatterSim's state.rgb is
BGR), depth (H, W) float32 metres (z-depth unless said otherwise, 0 = nothing hit), semantic
categories (H, W) int32 mpcat40 indices (0 = void) and instances (H, W) int32 (-1 = none).

The drop-in Matterport3D simulator is the separate module ``MatterSim`` (batch API) and
``v01/MatterSim`` (v0.1 single-agent API); see docs/PYTHON.md.
"""

import json as _json
import math as _math

from . import _core
from ._core import Error, FeatureExtractor, NavGraph  # noqa: F401

__all__ = [
    "Error", "NavGraph", "load_graph", "load_scene", "Renderer", "FeatureExtractor", "read_features",
    "write_features", "skybox_view", "colorize_labels", "read_image", "read_depth", "write_image",
    "generate_house", "generate_dataset", "evaluate", "VIEW_COUNT", "view_heading",
    "view_elevation",
]

VIEW_COUNT = 36  #: discretized views per viewpoint (12 headings x 3 elevations)


def view_heading(view_index):
    """Heading of discretized view `view_index` (0..35), radians: (i % 12) * 30 degrees."""
    return (view_index % 12) * _math.pi / 6


def view_elevation(view_index):
    """Elevation of discretized view `view_index`, radians: -30, 0 or +30 degrees."""
    return (view_index // 12 - 1) * _math.pi / 6


def load_graph(path, scan=""):
    """Loads one ``<scan>_connectivity.json`` file (scan id from the file name unless given).

    The NavGraph has ``scan``, ``len()``, ``viewpoint_ids``, ``positions`` (N, 3) camera
    centres in metres, ``poses`` (N, 4, 4) camera-to-world, ``heights`` (m), ``included``
    (N,) bool, ``edges`` ((E, 2) int32 index pairs, (E,) metres), ``index(id)``,
    ``distance(a, b)`` (geodesic metres, inf if unreachable; ids or indices),
    ``distances()`` (N, N), ``shortest_path(a, b)`` (ids), ``neighbors(v)`` (ids),
    ``navigable(v, heading, elevation, width=640, height=480, vfov=pi/3)`` (MatterSim's
    navigable locations: (id, rel_heading, rel_elevation, rel_distance), index 0 = v) and
    ``to_json()``.
    """
    return _core.NavGraph.load(path, scan)


class Renderer:
    """Renders views of a mesh (GLB, OBJ, PLY) with justask's renderers.

    ``backend``: "auto" (EGL on a GPU, else Embree on the CPU), "egl", "osmesa" or
    "embree". Positions are camera centres (x, y, z) in metres, world z-up. Each render
    returns a dict of numpy arrays: "rgb" (H, W, 3) uint8 RGB, with ``depth`` "depth"
    (H, W) float32 metres (z-depth, or distance to the camera centre with ``euclidean``),
    with ``semantic`` "category" and "instance" (H, W) int32. ``unlit`` shows albedo only
    (photographic meshes); the default lights procedural houses with a headlight.
    """

    def __init__(self, backend="auto", threads=0):
        self._r = _core.Renderer(backend, threads)

    @property
    def description(self):
        """The backend in use, e.g. "embree (2 threads)"."""
        return self._r.description

    def set_scene(self, path, y_up=False):
        """Loads a mesh; ``y_up`` for habitat-style GLBs (turned z-up)."""
        self._r.set_scene(path, y_up)

    def render(self, position, heading=0.0, elevation=0.0, width=640, height=480,
               vfov=_math.radians(60), rgb=True, depth=False, semantic=False, unlit=False,
               euclidean=False, antialias=1):
        """One pinhole view (vfov vertical, radians; square pixels)."""
        return self._r.render(list(position), heading, elevation, width, height, vfov, rgb,
                              depth, semantic, unlit, euclidean, antialias)

    def render_views(self, position, width=640, height=480, vfov=_math.radians(60), rgb=True,
                     depth=False, semantic=False, unlit=False, euclidean=False, antialias=1):
        """The 36 discretized views in viewIndex order: arrays gain a first axis of 36
        (view i: heading (i % 12) * 30 deg, elevation (i // 12 - 1) * 30 deg)."""
        return self._r.render_views(list(position), width, height, vfov, rgb, depth, semantic,
                                    unlit, euclidean, antialias)

    def render_equirect(self, position, width=2048, height=1024, rgb=True, depth=False,
                        semantic=False, unlit=False, antialias=1):
        """Equirectangular panorama: column c looks at heading 2 pi (c + 0.5) / W (heading 0
        = +y at the left edge), row r at elevation pi/2 - pi (r + 0.5) / H; depth is
        euclidean metres."""
        return self._r.render_equirect(list(position), width, height, rgb, depth, semantic,
                                       unlit, antialias)

    def render_snapshot(self, graph, viewpoint, heading, elevation=0.0, candidates=None,
                        kind="panorama", width=640, height=480, vfov=_math.radians(60)):
        """The asking snapshot: the picture a person sees when the agent asks at
        ``viewpoint`` (id or index of ``graph``, a NavGraph of the scene set with
        ``set_scene``) looking at ``heading`` / ``elevation`` (radians).

        ``candidates``: the viewpoints (ids or indices) to mark as numbered markers on the
        floor, numbered 1.. in that order (the agent's action indices); default every
        neighbour of ``viewpoint`` in the graph (the panoramic action space). ``kind``:
        "panorama" (a 360-degree strip with every candidate's badge above the view) or
        "view" (the view with compass and legend). Returns {"rgb": (H', W', 3) uint8 RGB,
        "markers": [{"label", "viewpoint", "x", "y" (badge centre, pixels), "radius",
        "visible" (not hidden by the scene)}]}, the same image as ``justask render
        --snapshot``. The scene set with ``set_scene`` is kept.
        """
        if candidates is not None:
            candidates = list(candidates)
        return self._r.render_snapshot(graph, viewpoint, heading, elevation, candidates, kind,
                                       width, height, vfov)

    def render_skybox(self, pose, size=1024, depth=False, unlit=False):
        """Matterport skybox faces of a viewpoint (``pose``: its 4x4 connectivity pose):
        "rgb" (6, size, size, 3) uint8 RGB in skybox order 0..5, "depth" (6, size, size)
        euclidean metres. MatterSim renders them as the scan's own skyboxes."""
        return self._r.render_skybox(pose, size, depth, unlit)


def skybox_view(skybox_dir, pano, pose, heading, elevation, width=640, height=480,
                vfov=_math.radians(60), depth=False):
    """A view rendered from Matterport skybox images exactly as MatterSim renders it.

    ``skybox_dir`` holds ``<pano>_skybox_small.jpg`` (or the six ``_skybox<k>_sami.jpg``
    faces, and ``<pano>_skybox_depth_small.png`` for depth); ``pose`` is the viewpoint's
    4x4 connectivity pose. Returns {"bgr": (H, W, 3) uint8 BGR, "depth": (H, W) uint16
    z-depth in 0.25 mm units}.
    """
    return _core.skybox_view(skybox_dir, pano, pose, heading, elevation, width, height, vfov,
                             depth)


def colorize_labels(category):
    """(H, W) mpcat40 categories to (H, W, 3) uint8 RGB display colours."""
    return _core.colorize_labels(category)


def read_image(path):
    """PNG / JPEG to (H, W, 3) uint8 RGB."""
    return _core.read_image(path)


def read_depth(path):
    """A 16-bit millimetre depth PNG (what `justask render --depth` writes) to (H, W)
    float32 metres (0 = nothing hit)."""
    return _core.read_depth(path)


def write_image(path, image, jpeg_quality=95):
    """(H, W, 3) uint8 RGB to PNG or JPEG (by extension), atomically."""
    _core.write_image(path, image, jpeg_quality)


def read_features(path):
    """Reads an R2R TSV (``ResNet-152-imagenet.tsv`` layout) or HDF5 (.h5/.hdf5) feature
    store: {"<scan>_<viewpoint>": (36, D) float32 in viewIndex order}."""
    return _core.read_features(path)


def write_features(path, features, image_w=640, image_h=480, vfov=60, precision="float32"):
    """Writes a feature store by extension (.tsv, .h5, .hdf5), atomically. ``features``
    maps "<scan>_<viewpoint>" or (scan, viewpoint) to (36, D) arrays; ``vfov`` in degrees
    (the TSV column); ``precision`` "float32" or "float16" (HDF5 only)."""
    _core.write_features(path, dict(features), image_w, image_h, vfov, precision)


def load_scene(path, y_up=False):
    """Loads a mesh (GLB, OBJ, PLY; Matterport's semantic sidecars when beside it) as numpy
    arrays, world z-up, metres (``y_up`` turns habitat-style GLBs). Returns {"scan",
    "positions" (V, 3) float32, "normals" (V, 3), "triangles_index" (T, 3) uint32,
    "triangles" (T), per triangle "category" (T,) int32 mpcat40 (0 = void), "instance" and
    "room" (T,) int32 (-1 = none), "rooms" [{"index", "type", "code", "level", "bounds"}],
    "levels", "bounds" [(min x, y, z), (max x, y, z)]}."""
    return _core.load_scene(path, y_up)


def generate_house(seed=1, out="", furnish=True):
    """Generates a procedural house (z-up, metres); writes a GLB when ``out`` is given.
    Returns the house as ``load_scene`` does."""
    return _core.generate_house(seed, out, furnish)


def generate_dataset(out, houses=30, unseen=6, paths=60, seed=1, threads=0, progress=False):
    """Builds (or finishes) a procedural dataset in the Matterport3D / R2R layout:
    ``out/scans/<scan>/<scan>.glb``, ``out/connectivity/``, ``out/tasks/R2R_<split>.json``.
    Returns its figures (houses, viewpoints, edges, paths and instructions per split...)."""
    return _core.generate_dataset(out, houses, unseen, paths, seed, threads, progress)


def evaluate(graphs, tasks, trajectories, threshold=3.0, require_all=True):
    """Scores R2R trajectories with every metric (NE, SR, OSR, TL, SPL, nDTW, SDTW and the
    asking figures).

    ``graphs``: connectivity folder (with scans.txt); ``tasks``: an R2R task file;
    ``trajectories``: a submission file path or a list of {"instr_id", "trajectory":
    [[viewpoint, heading, elevation], ...]} dicts. Returns (summary dict, list of
    per-episode dicts); distances in metres, rates in [0, 1].
    """
    if isinstance(trajectories, str):
        with open(trajectories) as f:
            text = f.read()
    else:
        text = _json.dumps(list(trajectories))
    return _core.evaluate(graphs, tasks, text, threshold, require_all)
