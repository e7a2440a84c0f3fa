#!/usr/bin/env python3
"""Small test avatars for the web page's avatar loader, written as GLB by hand (the format is simple enough,
and the test then depends on no writer that shares code with a reader): a green box along every
humanoid bone, each skinned rigidly to its bone, on a humanoid smaller than d2m's default character
and resting in an A-pose (the arms 40 degrees down, by rotations on the upper arms), so a loader that
ignores the rest pose draws the arms too low. Kinds:
  vrm0     VRM 0.x: nodes named J0, J1, ... (only the VRM bone map says which is which), facing -Z
  vrm1     VRM 1.0 (VRMC_vrm), nodes J0, J1, ..., facing +Z
  gltf     a plain glTF rig with Mixamo's bone names ("mixamorig:LeftForeArm"), no VRM extension
  nobones  a skinned glTF whose nodes are named like nothing humanoid
Usage: make_test_avatar.py KIND OUT.glb"""
import json
import math
import struct
import sys

# rt/motion/humanoid's bones: name, parent, rest direction, length as a fraction of the hip height.
FOOT = (0.0, -0.5, 0.866)
BONES = [
    ("Hips", -1, (0, 1, 0), 0.11), ("Spine", 0, (0, 1, 0), 0.13), ("Chest", 1, (0, 1, 0), 0.13),
    ("UpperChest", 2, (0, 1, 0), 0.15), ("Neck", 3, (0, 1, 0), 0.10), ("Head", 4, (0, 1, 0), 0.22),
    ("LeftShoulder", 3, (1, 0, 0), 0.17), ("LeftUpperArm", 6, (1, 0, 0), 0.30), ("LeftLowerArm", 7, (1, 0, 0), 0.27),
    ("LeftHand", 8, (1, 0, 0), 0.19),
    ("RightShoulder", 3, (-1, 0, 0), 0.17), ("RightUpperArm", 10, (-1, 0, 0), 0.30), ("RightLowerArm", 11, (-1, 0, 0), 0.27),
    ("RightHand", 12, (-1, 0, 0), 0.19),
    ("LeftUpperLeg", 0, (0, -1, 0), 0.45), ("LeftLowerLeg", 14, (0, -1, 0), 0.44), ("LeftFoot", 15, FOOT, 0.16),
    ("LeftToes", 16, (0, 0, 1), 0.06),
    ("RightUpperLeg", 0, (0, -1, 0), 0.45), ("RightLowerLeg", 18, (0, -1, 0), 0.44), ("RightFoot", 19, FOOT, 0.16),
    ("RightToes", 20, (0, 0, 1), 0.06),
]
NEXT = [1, 2, 3, 4, 5, -1, 7, 8, 9, -1, 11, 12, 13, -1, 15, 16, 17, -1, 19, 20, 21, -1]
MIXAMO = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
          "RightShoulder", "RightArm", "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
          "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"]
GREEN = [0.15, 0.8, 0.25, 1.0]
HIP_HEIGHT = 0.8  # smaller than the default character's


def norm(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v)


def quat_axis(axis, angle):
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))  # x, y, z, w


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)


def rotate(q, v):
    x, y, z, w = q
    p = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-x, -y, -z, w))
    return p[:3]


def main():
    kind, out = sys.argv[1], sys.argv[2]
    h = HIP_HEIGHT
    offsets = []
    for b, (name, parent, _, _) in enumerate(BONES):
        if parent < 0:
            offsets.append((0.0, h, 0.0))
        elif name in ("LeftUpperLeg", "RightUpperLeg"):
            offsets.append((0.09 * h if name.startswith("Left") else -0.09 * h, 0.0, 0.0))
        elif name in ("LeftShoulder", "RightShoulder"):
            offsets.append((0.02 * h if name.startswith("Left") else -0.02 * h, 0.13 * h, 0.0))
        else:
            d = norm(BONES[parent][2])
            offsets.append(tuple(x * BONES[parent][3] * h for x in d))
    local = [(0.0, 0.0, 0.0, 1.0)] * len(BONES)
    local[7] = quat_axis((0, 0, 1), math.radians(-40))  # A-pose: the left arm down
    local[11] = quat_axis((0, 0, 1), math.radians(40))
    facing = quat_axis((0, 1, 0), math.pi) if kind == "vrm0" else (0.0, 0.0, 0.0, 1.0)
    trans = list(offsets)
    trans[0] = rotate(facing, offsets[0])
    local[0] = quat_mul(facing, local[0])
    # World rotations and positions of the rest (bind) pose.
    wrot, wpos = [], []
    for b, (_, parent, _, _) in enumerate(BONES):
        if parent < 0:
            wrot.append(local[b])
            wpos.append(trans[b])
        else:
            wrot.append(quat_mul(wrot[parent], local[b]))
            p = rotate(wrot[parent], trans[b])
            wpos.append(tuple(wpos[parent][k] + p[k] for k in range(3)))

    pos, nrm, joints, weights, idx = [], [], [], [], []
    for b, (name, _, d, length) in enumerate(BONES):
        to = offsets[NEXT[b]] if NEXT[b] >= 0 else tuple(x * length * h for x in norm(d))
        n = math.sqrt(sum(x * x for x in to))
        dd = tuple(x / n for x in to)
        half = 0.1 if b <= 3 else 0.08 if name == "Head" else 0.035
        side = (1, 0, 0) if abs(dd[1]) > 0.9 else (0, 1, 0)
        u = norm((dd[1] * side[2] - dd[2] * side[1], dd[2] * side[0] - dd[0] * side[2], dd[0] * side[1] - dd[1] * side[0]))
        v = (dd[1] * u[2] - dd[2] * u[1], dd[2] * u[0] - dd[0] * u[2], dd[0] * u[1] - dd[1] * u[0])
        corners = []
        for k in range(8):
            along = tuple(to[i] + dd[i] * half * 0.5 for i in range(3)) if k & 1 else tuple(-dd[i] * half * 0.5 for i in range(3))
            su = half if k & 2 else -half
            sv = half if k & 4 else -half
            corners.append(tuple(along[i] + su * u[i] + sv * v[i] for i in range(3)))
        # Four vertices a face, with its normal (VRM materials shade by normals).
        for f, n in (((0, 1, 3, 2), tuple(-x for x in v)), ((4, 6, 7, 5), v), ((0, 4, 5, 1), tuple(-x for x in u)),
                     ((2, 3, 7, 6), u), ((0, 2, 6, 4), tuple(-x for x in dd)), ((1, 5, 7, 3), dd)):
            base = len(pos)
            for k in f:
                r = rotate(wrot[b], corners[k])
                pos.append(tuple(wpos[b][i] + r[i] for i in range(3)))
                nrm.append(rotate(wrot[b], n))
                joints.append((b, 0, 0, 0))
                weights.append((1.0, 0.0, 0.0, 0.0))
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]

    ibm = []
    for b in range(len(BONES)):
        # The inverse of a rigid transform: R^T and -R^T t, column-major.
        x, y, z, w = wrot[b]
        inv = (-x, -y, -z, w)
        cols = [rotate(inv, e) for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
        t = rotate(inv, wpos[b])
        for c in cols:
            ibm += [c[0], c[1], c[2], 0.0]
        ibm += [-t[0], -t[1], -t[2], 1.0]

    blob = bytearray()
    views, accessors = [], []

    def add(data, target=None):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), **({"target": target} if target else {})})
        blob.extend(data)
        return len(views) - 1

    def accessor(view, ctype, count, atype, **extra):
        accessors.append({"bufferView": view, "componentType": ctype, "count": count, "type": atype, **extra})
        return len(accessors) - 1

    flat = [c for p in pos for c in p]
    lo = [min(p[i] for p in pos) for i in range(3)]
    hi = [max(p[i] for p in pos) for i in range(3)]
    a_pos = accessor(add(struct.pack(f"<{len(flat)}f", *flat), 34962), 5126, len(pos), "VEC3", min=lo, max=hi)
    a_n = accessor(add(struct.pack(f"<{3 * len(nrm)}f", *[c for n in nrm for c in n]), 34962), 5126, len(nrm), "VEC3")
    a_j = accessor(add(bytes(c for j in joints for c in j), 34962), 5121, len(joints), "VEC4")
    a_w = accessor(add(struct.pack(f"<{4 * len(weights)}f", *[c for w in weights for c in w]), 34962), 5126, len(weights), "VEC4")
    a_i = accessor(add(struct.pack(f"<{len(idx)}H", *idx), 34963), 5123, len(idx), "SCALAR")
    a_ibm = accessor(add(struct.pack(f"<{len(ibm)}f", *ibm)), 5126, len(BONES), "MAT4")

    def node_name(b):
        if kind == "gltf":
            return "mixamorig:" + MIXAMO[b]
        if kind == "nobones":
            return f"Part{b}"
        return f"J{b}"

    # Node 0 is a root above the hips, as in exported avatars; the bones are nodes 1-22, the mesh 23.
    nodes = [{"name": "Root", "children": [1]}]
    for b in range(len(BONES)):
        n = {"name": node_name(b), "translation": list(trans[b])}
        if local[b] != (0.0, 0.0, 0.0, 1.0):
            n["rotation"] = list(local[b])
        kids = [c + 1 for c in range(len(BONES)) if BONES[c][1] == b]
        if kids:
            n["children"] = kids
        nodes.append(n)
    nodes.append({"name": "Body", "mesh": 0, "skin": 0})
    gltf = {
        "asset": {"version": "2.0", "generator": "d2m tests/browser/make_test_avatar.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, len(BONES) + 1]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": a_pos, "NORMAL": a_n, "JOINTS_0": a_j, "WEIGHTS_0": a_w}, "indices": a_i, "material": 0}]}],
        "materials": [{"name": "green", "pbrMetallicRoughness": {"baseColorFactor": GREEN, "metallicFactor": 0.0, "roughnessFactor": 0.7}}],
        "skins": [{"joints": list(range(1, len(BONES) + 1)), "inverseBindMatrices": a_ibm}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    vrm_name = lambda b: BONES[b][0][0].lower() + BONES[b][0][1:]
    if kind == "vrm0":
        gltf["extensionsUsed"] = ["VRM"]
        gltf["extensions"] = {"VRM": {
            "specVersion": "0.0", "exporterVersion": "d2m tests",
            "meta": {"title": "d2m test avatar", "version": "1", "author": "d2m tests", "allowedUserName": "Everyone",
                     "violentUssageName": "Allow", "sexualUssageName": "Allow", "commercialUssageName": "Allow",
                     "licenseName": "CC0"},
            "humanoid": {"humanBones": [{"bone": vrm_name(b), "node": b + 1, "useDefaultValues": True} for b in range(len(BONES))],
                         "armStretch": 0.05, "legStretch": 0.05, "upperArmTwist": 0.5, "lowerArmTwist": 0.5,
                         "upperLegTwist": 0.5, "lowerLegTwist": 0.5, "feetSpacing": 0, "hasTranslationDoF": False},
            "firstPerson": {"firstPersonBone": 6, "firstPersonBoneOffset": {"x": 0, "y": 0.06, "z": 0},
                            "meshAnnotations": [], "lookAtTypeName": "Bone"},
            "blendShapeMaster": {"blendShapeGroups": []},
            "secondaryAnimation": {"boneGroups": [], "colliderGroups": []},
            # MToon, as VRM 0.x avatars are drawn (three-vrm makes its shader of this).
            "materialProperties": [{"name": "green", "shader": "VRM/MToon", "renderQueue": 2000,
                                    "floatProperties": {"_Cutoff": 0.5, "_BumpScale": 1, "_ReceiveShadowRate": 1, "_ShadingGradeRate": 1,
                                                        "_ShadeShift": 0, "_ShadeToony": 0.9, "_LightColorAttenuation": 0,
                                                        "_IndirectLightIntensity": 0.1, "_RimLightingMix": 0, "_RimFresnelPower": 1,
                                                        "_RimLift": 0, "_OutlineWidth": 0, "_OutlineScaledMaxDistance": 1,
                                                        "_OutlineLightingMix": 1, "_DebugMode": 0, "_BlendMode": 0, "_OutlineWidthMode": 0,
                                                        "_OutlineColorMode": 0, "_CullMode": 2, "_OutlineCullMode": 1, "_SrcBlend": 1,
                                                        "_DstBlend": 0, "_ZWrite": 1},
                                    "vectorProperties": {"_Color": GREEN, "_ShadeColor": [0.08, 0.45, 0.12, 1], "_MainTex": [0, 0, 1, 1],
                                                         "_EmissionColor": [0, 0, 0, 1], "_RimColor": [0, 0, 0, 1],
                                                         "_OutlineColor": [0, 0, 0, 1]},
                                    "textureProperties": {}, "keywordMap": {}, "tagMap": {"RenderType": "Opaque"}}],
        }}
    elif kind == "vrm1":
        gltf["extensionsUsed"] = ["VRMC_vrm"]
        gltf["extensions"] = {"VRMC_vrm": {
            "specVersion": "1.0",
            "meta": {"name": "d2m test avatar", "version": "1", "authors": ["d2m tests"]},
            "humanoid": {"humanBones": {vrm_name(b): {"node": b + 1} for b in range(len(BONES))}},
        }}
    elif kind not in ("gltf", "nobones"):
        sys.exit(f"unknown kind {kind}")

    body = json.dumps(gltf, separators=(",", ":")).encode()
    body += b" " * (-len(body) % 4)
    while len(blob) % 4:
        blob.append(0)
    glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(body) + 8 + len(blob))
    glb += struct.pack("<I4s", len(body), b"JSON") + body + struct.pack("<I4s", len(blob), b"BIN\0") + bytes(blob)
    with open(out, "wb") as f:
        f.write(glb)


if __name__ == "__main__":
    main()
