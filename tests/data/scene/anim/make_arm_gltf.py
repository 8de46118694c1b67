#!/usr/bin/env python3
"""Writes arm.gltf (run in this folder): a glTF 2.0 file, its buffer embedded as base64, for
tests/scene/test_gltf_animation.cpp. Three nodes place one quad each: Base at (2, 0, 0), its
child Arm at (0, 1, 0) in Base, and Still at (-3, 0, 0). Animation "Wave" (2 s) moves Arm:
translation LINEAR (0 1 0) -> (1 1 0) -> (0 1 0) at 0, 1, 2 s; rotation STEP, the identity
from 0 s, 90 degrees about +Y from 1 s."""
import base64, json, struct, math
pos = [0,0,0, 1,0,0, 1,1,0, 0,1,0]
idx = [0,1,2, 0,2,3]
t1 = [0.0, 1.0, 2.0]
v1 = [0,1,0, 1,1,0, 0,1,0]
t2 = [0.0, 1.0]
s = math.sin(math.pi/4); c = math.cos(math.pi/4)
v2 = [0,0,0,1, 0,s,0,c]  # x y z w: identity, 90 degrees about +Y
b = struct.pack('<12f', *pos) + struct.pack('<6H', *idx) + struct.pack('<3f', *t1) + struct.pack('<9f', *v1) \
    + struct.pack('<2f', *t2) + struct.pack('<8f', *v2)
views = []; off = 0
for n in (48, 12, 12, 36, 8, 32):
    views.append({"buffer": 0, "byteOffset": off, "byteLength": n}); off += n
acc = [
  {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
  {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
  {"bufferView": 2, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0], "max": [2]},
  {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"},
  {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
  {"bufferView": 5, "componentType": 5126, "count": 2, "type": "VEC4"},
]
g = {
  "asset": {"version": "2.0", "generator": "hand-written for tourgen's tests"},
  "scene": 0,
  "scenes": [{"nodes": [0, 2]}],
  "nodes": [
    {"name": "Base", "translation": [2, 0, 0], "mesh": 0, "children": [1]},
    {"name": "Arm", "translation": [0, 1, 0], "mesh": 0},
    {"name": "Still", "translation": [-3, 0, 0], "mesh": 0},
  ],
  "meshes": [{"name": "Quad", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "animations": [{"name": "Wave", "channels": [
      {"sampler": 0, "target": {"node": 1, "path": "translation"}},
      {"sampler": 1, "target": {"node": 1, "path": "rotation"}}],
    "samplers": [{"input": 2, "output": 3, "interpolation": "LINEAR"},
                 {"input": 4, "output": 5, "interpolation": "STEP"}]}],
  "accessors": acc, "bufferViews": views,
  "buffers": [{"byteLength": len(b), "uri": "data:application/octet-stream;base64," + base64.b64encode(b).decode()}],
}
open('arm.gltf', 'w').write(json.dumps(g, indent=1) + "\n")
