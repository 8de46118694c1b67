#!/usr/bin/env python3
"""Writes arm.gltf and still.gltf (run in this folder): glTF 2.0 files, their buffers embedded
as base64, for tests/scene/test_gltf_animation.cpp. Three nodes place one quad each: Base at
(2, 0, 0), its child Arm at (0, 1, 0) in Base, and Still at (-3, 0, 0). In arm.gltf, animation
"Wave" (2 s) moves Arm: translation LINEAR (0 1 0) -> (1 1 0) -> (0 1 0) at 0, 1, 2 s; rotation
STEP, the identity from 0 s, 90 degrees about +Y from 1 s. still.gltf is the same with every
key at 0 s (an animation of no duration, which tourgen does not play)."""
import base64, json, math, struct

POS = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]
IDX = [0, 1, 2, 0, 2, 3]
MOVE = [0, 1, 0, 1, 1, 0, 0, 1, 0]
S, C = math.sin(math.pi / 4), math.cos(math.pi / 4)
TURN = [0, 0, 0, 1, 0, S, 0, C]  # x y z w: the identity, 90 degrees about +Y


def write(name, move_times, turn_times):
    b = (struct.pack('<12f', *POS) + struct.pack('<6H', *IDX) + struct.pack('<3f', *move_times) +
         struct.pack('<9f', *MOVE) + struct.pack('<2f', *turn_times) + struct.pack('<8f', *TURN))
    views, off = [], 0
    for n in (48, 12, 12, 36, 8, 32):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": n})
        off += n
    acc = [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
        {"bufferView": 2, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [min(move_times)], "max": [max(move_times)]},
        {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"bufferView": 4, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [min(turn_times)], "max": [max(turn_times)]},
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
    with open(name, 'w') as f:
        f.write(json.dumps(g, indent=1) + "\n")


write('arm.gltf', [0.0, 1.0, 2.0], [0.0, 1.0])
write('still.gltf', [0.0, 0.0, 0.0], [0.0, 0.0])
