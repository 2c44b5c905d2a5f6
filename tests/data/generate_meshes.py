#!/usr/bin/env python3
"""Writes the small generated glTF test meshes: the bad ones in tests/data/bad/ (NaN, infinite
normal, one point, lines only, only zero-area triangles) and the usable-but-imperfect cube in
tests/data/meshes/. Run from the repository root: python3 tests/data/generate_meshes.py"""
import base64, json, struct, math, sys
def gltf(path, positions, indices=None, normals=None, mode=4):
    data = b"".join(struct.pack("<3f", *p) for p in positions)
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(data)}]
    acc = [{"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3"}]
    attrs = {"POSITION": 0}
    if normals is not None:
        nd = b"".join(struct.pack("<3f", *n) for n in normals)
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(nd)})
        acc.append({"bufferView": len(views)-1, "componentType": 5126, "count": len(normals), "type": "VEC3"})
        attrs["NORMAL"] = len(acc)-1
        data += nd
    prim = {"attributes": attrs, "mode": mode}
    if indices is not None:
        idx = b"".join(struct.pack("<I", i) for i in indices)
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(idx)})
        acc.append({"bufferView": len(views)-1, "componentType": 5125, "count": len(indices), "type": "SCALAR"})
        prim["indices"] = len(acc)-1
        data += idx
    doc = {"asset": {"version": "2.0"},
           "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
           "bufferViews": views, "accessors": acc, "meshes": [{"primitives": [prim]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
tri = [(0,0,0),(1,0,0),(0,1,0)]
out = sys.argv[1] if len(sys.argv) > 1 else "tests/data/bad"
gltf(out + "/nan_position.gltf", [(0,0,0),(1,float("nan"),0),(0,1,0)], [0,1,2])
gltf(out + "/inf_normal.gltf", tri, [0,1,2], normals=[(0,0,1),(0,0,1),(float("inf"),0,1)])
gltf(out + "/one_point.gltf", [(0.5,0.5,0.5)]*3, [0,1,2])
gltf(out + "/lines_only.gltf", tri, [0,1,1,2], mode=1)
# Only zero-area triangles (collinear points): nothing drawable remains.
gltf(out + "/all_degenerate.gltf", [(0,0,0),(1,0,0),(2,0,0),(0,0,1)], [0,1,2, 0,2,1, 3,3,3])
if True:
    # A closed unit cube (12 triangles, outward winding) plus two zero-area triangles: usable.
    v = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
    quads = [(0,2,3,1), (4,5,7,6), (0,1,5,4), (2,6,7,3), (0,4,6,2), (1,3,7,5)]
    idx = []
    for a, b, c, d in quads:
        idx += [a, b, c, a, c, d]
    idx += [0, 1, 1, 2, 2, 2]
    gltf((sys.argv[2] if len(sys.argv) > 2 else "tests/data/meshes") + "/cube_with_degenerates.gltf", v, idx)
