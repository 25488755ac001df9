#!/usr/bin/python3
"""Writes the small seed files of fuzz/corpus/ that are not copied from a justask output.

Run with Debian's interpreter (/usr/bin/python3, python3-onnx) from the repository root:
    /usr/bin/python3 fuzz/make_seeds.py
The .house seed is the Matterport-style house of tests/scene/loader_test.cpp (kHouse). The
other seeds are justask's own outputs, kept as they were written: a procedural house's
connectivity file cut to its first 6 viewpoints, its semantic sidecar cut to 2 rooms, the
vocabulary of a small procedural dataset, the shipped robot URDF, feature stores written by
justask.write_features (float32 TSV and HDF5, float16 HDF5, D = 4), and the best.pt of a
one-iteration blind base agent (hidden 8, word embedding 4)."""
import json
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def put(name, data):
    path = os.path.join(ROOT, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def connectivity():
    vps = []
    for i, x in enumerate([0, 2, 4, 6]):
        vps.append({"image_id": "abcd"[i], "pose": [1, 0, 0, x, 0, 1, 0, 0, 0, 0, 1, 1.5, 0, 0, 0, 1],
                    "included": True, "height": 1.5,
                    "visible": [j != i for j in range(4)],
                    "unobstructed": [abs(j - i) == 1 for j in range(4)]})
    put("connectivity/corridor.json", json.dumps(vps))
    vps[2]["included"] = False
    put("connectivity/excluded.json", json.dumps(vps))


def tasks():
    t = [{"distance": 4.0, "scan": "fuzzscan", "path_id": 1, "path": ["a", "b", "c"], "heading": 0.0,
          "instructions": ["walk down the corridor and stop at the third door"]},
         {"distance": 6.0, "scan": "fuzzscan", "path_id": 2, "path": ["d", "c", "b", "a"], "heading": 3.14,
          "instructions": ["go back", "turn around and walk to the end"]}]
    put("tasks/two_paths.json", json.dumps(t))


def trajectories():
    put("trajectories/one.json", json.dumps([{"instr_id": "1_0", "trajectory": [["a", 0, 0], ["b", 0, 0], ["c", 0, 0]]}]))
    put("trajectories/asked.json", json.dumps([{"instr_id": "1_0", "trajectory": [["a", 0, 0], ["b", 0.5, 0], ["b", 0.5, 0], ["c", 0, 0]],
                                                 "asks": [{"step": 1, "viewpoint": "b", "answer": "c"}]}]))


def interactions():
    rec = {"instr_id": "1_0", "scan": "fuzzscan", "instruction": "walk down the corridor", "policy": "asa",
           "states": [{"viewpoint": "a", "heading": 0, "elevation": 0}, {"viewpoint": "b", "heading": 0, "elevation": 0}],
           "questions": [{"step": 1, "viewpoint": "b", "heading": 0, "answer": "c", "answer_label": 2,
                          "answer_seconds": 3.5}], "reached_goal": True}
    person = dict(rec, answered_by="person", session="0123456789abcdef")
    person["questions"] = [dict(rec["questions"][0], dont_know=True)]
    put("interactions/log.jsonl", json.dumps(rec) + "\n" + json.dumps(person) + "\n")


def sim_script():
    ep = {"mode": "discrete", "scan": "fuzzscan", "viewpoint": "a", "heading": 1.5708, "elevation": 0,
          "actions": [{"index": 1, "heading": 0, "elevation": 0}, {"index": 0, "heading": 0.5, "elevation": -0.3}]}
    cont = dict(ep, mode="continuous", actions=[{"index": 1, "heading": 0.1, "elevation": 0}])
    put("sim_script/episodes.jsonl", json.dumps(ep) + "\n\n" + json.dumps(cont) + "\n")


def ply():
    def header(fmt, nv, nf):
        return ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face %d\n"
                "property list uchar int vertex_indices\nproperty int material_id\nproperty int segment_id\n"
                "property int category_id\nend_header\n" % (fmt, nv, nf))
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.5, 0.5, 1)]
    faces = [([0, 1, 2], 1, 0, 3), ([0, 2, 3], 1, 1, 3), ([0, 1, 4, 3], 2, 2, 1)]
    b = header("binary_little_endian", len(verts), len(faces)).encode()
    for v in verts:
        b += struct.pack("<fffBBB", *v, 200, 100, 50)
    for f, m, s, c in faces:
        b += struct.pack("<B", len(f)) + struct.pack("<%di" % len(f), *f) + struct.pack("<iii", m, s, c)
    put("ply/binary.ply", b)
    a = header("ascii", len(verts), len(faces))
    a += "".join("%g %g %g 200 100 50\n" % v for v in verts)
    a += "".join("%d %s %d %d %d\n" % (len(f), " ".join(map(str, f)), m, s, c) for f, m, s, c in faces)
    put("ply/ascii.ply", a)


def glb():
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    idx = struct.pack("<3H", 0, 1, 2) + b"\0\0"
    binchunk = pos + idx
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
           "nodes": [{"children": [1]}, {"mesh": 0, "name": "sem_c3_i0_r0", "translation": [0, 0, 1]}],
           "meshes": [{"name": "sem_c3_i0_r0", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
           "buffers": [{"byteLength": len(binchunk)}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}
    js = json.dumps(doc).encode()
    js += b" " * ((4 - len(js) % 4) % 4)
    out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(binchunk))
    out += struct.pack("<I", len(js)) + b"JSON" + js + struct.pack("<I", len(binchunk)) + b"BIN\0" + binchunk
    put("glb/triangle.glb", out)


def obj():
    put("obj/cube.obj", "o sem_c3_i0_r0\n" + "".join("v %d %d %d\n" % (x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)) +
        "vn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 4/1/1 3/1/1\nf 5 6 8\nf 5 8 7\ng walls\nusemtl none\nf 1 5 7 3\n")


def urdf():
    # The shipped robot with other sizes (the shipped file itself is the other seed).
    text = open(os.path.join(os.path.dirname(ROOT), "..", "assets", "robots", "default.urdf")).read()
    text = text.replace('radius="0.2"', 'radius="0.3"').replace('xyz="0 0 1.5"', 'xyz="0 0 1.2"')
    put("urdf/wide_low.urdf", text)


def onnx_model():
    import numpy as np
    import onnx
    from onnx import helper, numpy_helper, TensorProto
    rng = np.random.default_rng(1)
    w1 = numpy_helper.from_array(rng.standard_normal((4, 3, 3, 3)).astype(np.float32) * 0.1, "w1")
    b1 = numpy_helper.from_array(np.zeros(4, np.float32), "b1")
    w2 = numpy_helper.from_array(rng.standard_normal((8, 4, 3, 3)).astype(np.float32) * 0.1, "w2")
    b2 = numpy_helper.from_array(np.zeros(8, np.float32), "b2")
    nodes = [helper.make_node("Conv", ["image", "w1", "b1"], ["c1"], kernel_shape=[3, 3], strides=[2, 2], pads=[1, 1, 1, 1]),
             helper.make_node("Relu", ["c1"], ["r1"]),
             helper.make_node("MaxPool", ["r1"], ["p1"], kernel_shape=[2, 2], strides=[2, 2]),
             helper.make_node("Conv", ["p1", "w2", "b2"], ["c2"], kernel_shape=[3, 3], strides=[1, 1], pads=[1, 1, 1, 1]),
             helper.make_node("Relu", ["c2"], ["r2"]),
             helper.make_node("GlobalAveragePool", ["r2"], ["g"]),
             helper.make_node("Flatten", ["g"], ["features"], axis=1)]
    graph = helper.make_graph(nodes, "fuzz_cnn",
                              [helper.make_tensor_value_info("image", TensorProto.FLOAT, ["N", 3, 32, 32])],
                              [helper.make_tensor_value_info("features", TensorProto.FLOAT, ["N", 8])],
                              initializer=[w1, b1, w2, b2])
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    data = model.SerializeToString()
    put("onnx/small_cnn.onnx", data)
    put("onnx_opencv/small_cnn.onnx", data)


def serve():
    put("serve_create/asa.json", '{"episode": "1_0", "policy": "asa"}')
    put("serve_create/mc.json", '{"episode": "1_0", "policy": "mc", "epsilon": 0.3}')
    put("serve_answer/label.json", '{"question": 0, "label": 2, "seconds": 4.5}')
    put("serve_answer/dont_know.json", '{"question": 1, "dont_know": true}')
    for name, p in [("root", "/"), ("index", "/index.html"), ("script", "/app.js"), ("style", "/style.css"),
                    ("bad_up", "/../CMakeLists.txt"), ("icon", "/favicon.svg")]:
        put("url_path/" + name, p)


if __name__ == "__main__":
    connectivity(); tasks(); trajectories(); interactions(); sim_script(); ply(); glb(); obj(); urdf()
    onnx_model(); serve()
