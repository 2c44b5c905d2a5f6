#!/usr/bin/env python3
"""Hostile glTF and scene files (issue 31), made at test time in a folder of their own.

Each case is a small model (a tetrahedron, or a chain of nodes) made wrong in one way an attacker
would try: a buffer uri naming a folder, a FIFO, a symlink out of the folder, `..` (plain and
percent-encoded), a 5 GiB sparse file behind a 96-byte buffer, nodes 20,000 deep, a skin whose
joints form a chain, JSON nested 100,000 deep, a 110 MB data uri. Large files are sparse. The
files outside the model folder a case might reach for (`secret.bin`) lie in the parent folder, so
a test can see that nothing read them.

`make(folder)` writes every case and returns {name: Case}; run as a script it writes them into the
folder given and prints the cases as JSON (a test runs it so, to keep its own memory small: the
peak resident memory of a child counts the parent's at the fork).
"""
import base64
import json
import os
import struct
import sys
from dataclasses import dataclass, field

# A tetrahedron: 4 positions (float VEC3) then 12 unsigned short indices.
POSITIONS = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
INDICES = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]
BIN = b"".join(struct.pack("<3f", *p) for p in POSITIONS) + struct.pack("<12H", *INDICES)  # 72 bytes


@dataclass
class Case:
    args: list          # program arguments, relative paths resolved against the case folder
    exit: int           # expected exit status
    message: str = ""   # a substring of the one error line (exit != 0)
    note: str = ""
    max_rss_mib: int = 0  # > 0: the resident memory the run may reach
    extra: dict = field(default_factory=dict)


def gltf_doc(buffer_uri, byte_length=len(BIN), nodes=None, scene_nodes=None, extra=None):
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": byte_length, "uri": buffer_uri}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 1]},
                      {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": nodes if nodes is not None else [{"mesh": 0}],
        "scenes": [{"nodes": scene_nodes if scene_nodes is not None else [0]}],
    }
    if extra:
        doc.update(extra)
    return doc


def data_uri(payload):
    return "data:application/octet-stream;base64," + base64.b64encode(payload).decode()


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def write_json(path, doc):
    write(path, json.dumps(doc))


def sparse(path, size, head=b""):
    """A file of `size` bytes that takes no disk space beyond `head`."""
    with open(path, "wb") as f:
        f.write(head)
        f.truncate(size)


def chain_nodes(depth):
    """Nodes 0 -> 1 -> ... -> depth - 1, the mesh on the deepest."""
    nodes = [{"children": [i + 1], "translation": [0.0, 0.0, 0.0]} for i in range(depth - 1)]
    nodes.append({"mesh": 0})
    return nodes


def skinned_chain(joints):
    """A tetrahedron skinned to the last of `joints` chained joint nodes (100k joints is legal glTF)."""
    count = 4
    joints_bin = struct.pack("<16H", *([0, 0, 0, 0] * count))
    weights_bin = struct.pack("<16f", *([1.0, 0.0, 0.0, 0.0] * count))
    blob = BIN + joints_bin + weights_bin
    nodes = [{"mesh": 0, "skin": 0}]
    nodes += [{"children": [2 + i] if i + 1 < joints else [], "translation": [0.0, 0.0, 0.0]} for i in range(joints)]
    doc = gltf_doc(data_uri(blob), len(blob), nodes=nodes, scene_nodes=[0, 1])
    doc["bufferViews"] += [{"buffer": 0, "byteOffset": 72, "byteLength": 32},
                           {"buffer": 0, "byteOffset": 104, "byteLength": 64}]
    doc["accessors"] += [{"bufferView": 2, "componentType": 5123, "count": 4, "type": "VEC4"},
                         {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC4"}]
    doc["meshes"][0]["primitives"][0]["attributes"].update({"JOINTS_0": 2, "WEIGHTS_0": 3})
    # Joint 0 is the deepest node of the chain: the pose multiplies every matrix above it.
    doc["skins"] = [{"joints": [joints] + list(range(1, joints))}]
    return doc


def make(root):
    """Writes every case under `root` (root/model/ holds the models, root/secret.bin lies outside)."""
    model = os.path.join(root, "model")
    os.makedirs(model, exist_ok=True)
    with open(os.path.join(root, "secret.bin"), "wb") as f:
        f.write(BIN)  # valid vertex data: if a loader reached it, the model would load
    with open(os.path.join(model, "ok.bin"), "wb") as f:
        f.write(BIN)
    cases = {}

    def case(name, doc, *args, **kw):
        path = os.path.join(model, name + ".gltf")
        if isinstance(doc, str):
            write(path, doc)
        else:
            write_json(path, doc)
        cases[name] = Case(["--mesh", path] + list(args), **kw)

    # Crashes.
    os.makedirs(os.path.join(model, "folder.bin"), exist_ok=True)
    case("buffer_folder", gltf_doc("folder.bin"), exit=1, message='buffer 0: uri "folder.bin": is a folder, not a regular file')
    case("node_chain_20k", gltf_doc("ok.bin", nodes=chain_nodes(20000)), "--scene-kind", exit=0,
         note="a legal 20,000-deep node chain loads")
    case("joint_chain_60k", skinned_chain(60000), "--scene-kind", exit=0,
         note="a skin of 60,000 chained joints loads and is posed without a crash")
    case("joint_chain_100k", skinned_chain(100000), exit=1, message="skin 0: joints: 100000 joints, more than the 65536")
    cycle = [{"mesh": 0}, {"children": [2]}, {"children": [1]}]  # 1 -> 2 -> 1, beside the scene's root
    case("node_cycle", gltf_doc("ok.bin", nodes=cycle), exit=1, message="the node hierarchy has a cycle")
    two = [{"children": [2]}, {"children": [2]}, {"mesh": 0}]
    case("node_two_parents", gltf_doc("ok.bin", nodes=two, scene_nodes=[0, 1]), exit=1,
         message="node 2: has two parents (nodes 0 and 1)")

    # Hangs and memory.
    os.mkfifo(os.path.join(model, "fifo.bin"))
    case("buffer_fifo", gltf_doc("fifo.bin"), exit=1, message='buffer 0: uri "fifo.bin": is a FIFO, not a regular file')
    sparse(os.path.join(model, "huge.bin"), 5 << 30, BIN)
    case("buffer_5g_sparse", gltf_doc("huge.bin", byte_length=96), exit=1,
         message='buffer 0: uri "huge.bin": the file has 5368709120 bytes, byteLength says 96', max_rss_mib=200)
    case("buffer_bytelength_huge", gltf_doc("ok.bin", byte_length=1 << 40), exit=1,
         message="buffer 0: byteLength 1099511627776 is more than the 1073741824 bytes", max_rss_mib=200)
    doc = gltf_doc("ok.bin")
    doc["images"] = [{"uri": "fifo.bin"}, {"uri": "../secret.bin"}]
    case("unused_images", doc, "--scene-kind", exit=0, note="images (a FIFO, a file outside) are never opened")
    depth = 100000
    case("json_deep", '{"asset": {"version": "2.0"}, "extras": ' + "[" * depth + "]" * depth + "}", exit=1,
         message="arrays and objects nest more than 64 deep")
    big = "data:application/octet-stream;base64," + "A" * (110 << 20)
    case("data_uri_110mb", gltf_doc(big, byte_length=72), exit=1,
         message="buffer 0: uri: the data uri \"data:application/octet-stream;base64,AAA...\" (115343397 bytes) holds 86507520 bytes, byteLength says 72",
         max_rss_mib=600)
    case("nodes_too_many", gltf_doc("ok.bin", nodes=[{}] * ((1 << 20) + 1)), exit=1,
         message="nodes: 1048577 nodes, more than the 1048576 a model may have")
    # 17 instances of a primitive of 2^20 - 1 vertices (a sparse buffer of zeros): the 17th passes 2^24.
    sparse(os.path.join(model, "mega.bin"), 12 << 20)
    doc = gltf_doc("mega.bin", byte_length=12 << 20, nodes=[{"mesh": 0}] * 17, scene_nodes=list(range(17)))
    doc["bufferViews"] = [{"buffer": 0, "byteLength": 12 << 20}]
    doc["accessors"] = [{"bufferView": 0, "componentType": 5126, "count": (1 << 20) - 1, "type": "VEC3"}]
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}}]}]
    case("vertices_too_many", doc, exit=1, message="the model would have more than the 16777216 vertices", max_rss_mib=900)

    # The other limits, each just past its bound, failing before the data they bound is read.
    # Triangles: 17 instances of a primitive of 2^20 triangles (a sparse index buffer of zeros).
    sparse(os.path.join(model, "tris.bin"), (12 << 20) + 12)
    doc = gltf_doc("tris.bin", byte_length=(12 << 20) + 12, nodes=[{"mesh": 0}] * 17, scene_nodes=list(range(17)))
    doc["bufferViews"] = [{"buffer": 0, "byteOffset": 0, "byteLength": 12}, {"buffer": 0, "byteOffset": 12, "byteLength": 12 << 20}]
    doc["accessors"] = [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]},
                        {"bufferView": 1, "componentType": 5125, "count": 3 << 20, "type": "SCALAR"}]
    case("triangles_too_many", doc, exit=1, message="the model would have more than the 16777216 triangles a model may have",
         max_rss_mib=900)
    # Keyframes: one sampler of 2^20 + 1 keyframes moving the mesh's node.
    keys = (1 << 20) + 1
    sparse(os.path.join(model, "keys.bin"), 96 + 16 * keys, BIN)
    doc = gltf_doc("keys.bin", byte_length=96 + 16 * keys)
    doc["bufferViews"] += [{"buffer": 0, "byteOffset": 96, "byteLength": 4 * keys},
                           {"buffer": 0, "byteOffset": 96 + 4 * keys, "byteLength": 12 * keys}]
    doc["accessors"] += [{"bufferView": 2, "componentType": 5126, "count": keys, "type": "SCALAR", "min": [0], "max": [0]},
                         {"bufferView": 3, "componentType": 5126, "count": keys, "type": "VEC3"}]
    doc["animations"] = [{"samplers": [{"input": 2, "output": 3}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
    case("keyframes_too_many", doc, exit=1, message="animation input: 1048577 keyframes, more than the 1048576 a sampler may have",
         max_rss_mib=400)
    # Morph deltas: 33 targets on 1048578 vertices (a multiple of 3; every target the same sparse accessor).
    verts = 3 * 349526
    sparse(os.path.join(model, "morph.bin"), 12 * verts, BIN[:48])  # a tetrahedron's corners first: the mesh is drawable
    doc = gltf_doc("morph.bin", byte_length=12 * verts)
    doc["bufferViews"] = [{"buffer": 0, "byteLength": 12 * verts}]
    doc["accessors"] = [{"bufferView": 0, "componentType": 5126, "count": verts, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]}]
    doc["meshes"] = [{"primitives": [{"attributes": {"POSITION": 0}, "targets": [{"POSITION": 0}] * 33}], "weights": [0.0] * 33}]
    case("morph_deltas_too_many", doc, exit=1, message="the morph targets add up to more than the 33554432 vertex deltas a model may have",
         max_rss_mib=900)
    # Joints: 17 skins of 65536 joints each (the same chained nodes), every skin used by a node.
    chain = skinned_chain(65536)
    skin = chain["skins"][0]
    chain["skins"] = [dict(skin) for _ in range(17)]
    chain["nodes"] += [{"mesh": 0, "skin": k} for k in range(1, 17)]
    chain["scenes"][0]["nodes"] += list(range(len(chain["nodes"]) - 16, len(chain["nodes"])))
    case("joints_too_many", chain, exit=1, message="joints: the skins in use have more than the 1048576 joints a model may have")
    # Buffers: three of 1 GiB each (sparse files; the limit is 2 GiB together), none read.
    for k in range(3):
        sparse(os.path.join(model, f"gig{k}.bin"), 1 << 30, BIN)
    doc = gltf_doc("gig0.bin", byte_length=1 << 30)
    doc["buffers"] += [{"byteLength": 1 << 30, "uri": "gig1.bin"}, {"byteLength": 1 << 30, "uri": "gig2.bin"}]
    case("buffers_too_large", doc, exit=1, message="buffer 2: the buffers add up to more than the 2147483648 bytes a model may have",
         max_rss_mib=200)

    # Reading outside the model's folder.
    case("uri_dotdot", gltf_doc("../secret.bin"), exit=1, message='buffer 0: uri "../secret.bin": resolves outside the model\'s folder')
    case("uri_percent_dotdot", gltf_doc("%2e%2e/secret.bin"), exit=1,
         message='buffer 0: uri "%2e%2e/secret.bin": resolves outside the model\'s folder')
    case("uri_etc_passwd", gltf_doc("../../../../../../../../etc/passwd", byte_length=72), "--dump-scene", "dump", exit=1,
         message="resolves outside the model's folder")
    os.symlink(os.path.join(root, "secret.bin"), os.path.join(model, "link.bin"))
    case("uri_symlink_out", gltf_doc("link.bin"), exit=1, message='buffer 0: uri "link.bin": resolves outside the model\'s folder')
    os.symlink("/dev/zero", os.path.join(model, "zero.bin"))
    case("uri_device", gltf_doc("zero.bin"), exit=1, message='buffer 0: uri "zero.bin": resolves outside the model\'s folder')
    case("uri_absolute", gltf_doc("/etc/passwd", byte_length=72), exit=1, message='buffer 0: uri "/etc/passwd": no such file',
         note="an absolute uri is taken inside the folder, as tinygltf joins it")

    # Scene files.
    def scene(name, text, *args, **kw):
        path = os.path.join(model, name + ".json")
        write(path, text if isinstance(text, str) else json.dumps(text))
        cases[name] = Case([path] + list(args), **kw)

    os.mkfifo(os.path.join(model, "scene_fifo.json"))
    cases["scene_fifo"] = Case([os.path.join(model, "scene_fifo.json")], exit=1, message="scene_fifo.json: is a FIFO, not a regular file")
    scene("scene_mesh_fifo", {"mesh": "fifo.glb"}, exit=1, message="fifo.glb: is a FIFO, not a regular file")
    os.mkfifo(os.path.join(model, "fifo.glb"))
    scene("scene_npy_fifo", {"mesh": "procedural:sphere", "material": {"density": {"kind": "npy", "file": "fifo.npy"}}}, exit=1,
          message="fifo.npy: is a FIFO, not a regular file")
    os.mkfifo(os.path.join(model, "fifo.npy"))
    scene("scene_deep", '{"mesh": "procedural:sphere", "camera": ' + "[" * depth + "]" * depth + "}", exit=1,
          message="arrays and objects nest more than 64 deep")
    scene("scene_long_key", '{"mesh": "procedural:sphere", "' + "k" * (20 << 20) + '": 1}', exit=1,
          message="more than the 16777216 bytes a scene file may have")
    scene("scene_long_value", {"mesh": "procedural:sphere", "deform": {"kind": "x" * 100000}}, exit=1,
          message='deform.kind: unknown deformer "xxxxxxxx')
    scene("camera_far_huge", {"mesh": "procedural:sphere", "camera": {"far": 3.5e38}}, exit=1,
          message="camera.far: must be at most camera.near x 1e+07")
    scene("object_beyond_far", {"mesh": "procedural:sphere", "camera": {"far": 1.0}}, exit=1,
          message="camera: the object (depth")
    scene("breathe_inside_out", {"mesh": "procedural:sphere", "deform": {"kind": "breathe", "amplitude": -5}}, exit=1,
          message="deform.amplitude: a breathing pulse must stay in (-1, 1) (a relative change of size), got -5")
    cases["cli_breathe_inside_out"] = Case(["--deform", "breathe", "--amplitude", "-5"], exit=2,
                                           message="--amplitude: a breathing pulse must stay in (-1, 1) (a relative change of size), got -5")
    return cases


if __name__ == "__main__":
    made = make(sys.argv[1] if len(sys.argv) > 1 else "hostile")
    json.dump({name: vars(c) for name, c in made.items()}, sys.stdout, indent=1)
