#!/usr/bin/env python3
"""Writes the skin / morph / animation cases of tests/data/bad/ (each wrong in one way).

A skinned triangle with two joints and a translation animation; every case changes one thing.
Run from anywhere: python3 tests/data/make_bad_deform.py (rewrites the files in tests/data/bad/, and
the unbroken model as tests/data/scenes/skinned_triangle.gltf).
"""
import base64
import copy
import json
import os
import struct

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bad")


def base_model():
    data = b""
    views = []

    def add(blob):
        nonlocal data
        while len(data) % 4:
            data += b"\0"
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(blob)})
        data += blob

    add(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))                     # 0 positions
    add(struct.pack("<3H", 0, 1, 2))                                       # 1 indices
    add(struct.pack("<12B", 0, 1, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0))           # 2 joints
    add(struct.pack("<12f", 1, 0, 0, 0, 0.5, 0.5, 0, 0, 1, 0, 0, 0))      # 3 weights
    identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    add(struct.pack("<32f", *(identity + identity)))                       # 4 inverse bind matrices
    add(struct.pack("<3f", 0, 0.5, 1))                                     # 5 keyframe times
    add(struct.pack("<9f", 0, 0, 0, 0, 0.2, 0, 0, 0, 0))                  # 6 translations
    return {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 4, "componentType": 5126, "count": 2, "type": "MAT4"},
            {"bufferView": 5, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0], "max": [1]},
            {"bufferView": 6, "componentType": 5126, "count": 3, "type": "VEC3"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3},
                                    "indices": 1}]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 4}],
        "nodes": [{"mesh": 0, "skin": 0}, {"children": [2]}, {"translation": [0, 1, 0]}],
        "animations": [{"samplers": [{"input": 5, "output": 6, "interpolation": "LINEAR"}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "translation"}}]}],
        "scenes": [{"nodes": [0, 1]}],
        "scene": 0,
    }


def joints_out_of_range(m):
    # Vertex 1's second joint index becomes 5 (the skin has 2 joints).
    raw = bytearray(base64.b64decode(m["buffers"][0]["uri"].split(",", 1)[1]))
    offset = m["bufferViews"][2]["byteOffset"]
    raw[offset + 5] = 5
    m["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bytes(raw)).decode()


def weights_past_end(m):
    m["accessors"][3]["count"] = 30


def no_joints(m):
    del m["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"]


def bad_joint_node(m):
    m["skins"][0]["joints"] = [1, 9]


def short_inverse_bind(m):
    m["accessors"][4]["count"] = 1


def bad_path(m):
    m["animations"][0]["channels"][0]["target"]["path"] = "colour"


def decreasing_times(m):
    raw = bytearray(base64.b64decode(m["buffers"][0]["uri"].split(",", 1)[1]))
    offset = m["bufferViews"][5]["byteOffset"]
    raw[offset:offset + 12] = struct.pack("<3f", 0, 1, 0.5)
    m["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(bytes(raw)).decode()


def output_count(m):
    m["accessors"][6]["count"] = 2


def weights_without_targets(m):
    m["animations"][0]["channels"][0]["target"]["path"] = "weights"
    m["animations"][0]["channels"][0]["target"]["node"] = 0


def bad_interpolation(m):
    m["animations"][0]["samplers"][0]["interpolation"] = "BEZIER"


CASES = {
    "skin_joint_out_of_range.gltf": joints_out_of_range,
    "skin_weights_past_end.gltf": weights_past_end,
    "skin_no_joints.gltf": no_joints,
    "skin_bad_joint_node.gltf": bad_joint_node,
    "skin_short_inverse_bind.gltf": short_inverse_bind,
    "anim_bad_path.gltf": bad_path,
    "anim_decreasing_times.gltf": decreasing_times,
    "anim_output_count.gltf": output_count,
    "anim_weights_without_targets.gltf": weights_without_targets,
    "anim_bad_interpolation.gltf": bad_interpolation,
}

if __name__ == "__main__":
    # The unbroken model, for the loader's positive test (tests/deform_test.cpp).
    with open(os.path.join(os.path.dirname(HERE), "scenes", "skinned_triangle.gltf"), "w") as f:
        json.dump(base_model(), f, indent=1)
        f.write("\n")
    for name, change in CASES.items():
        model = copy.deepcopy(base_model())
        change(model)
        with open(os.path.join(HERE, name), "w") as f:
            json.dump(model, f, indent=1)
            f.write("\n")
