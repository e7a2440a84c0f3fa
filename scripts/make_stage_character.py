#!/usr/bin/env python3
"""Writes d2m's default stage character, data/characters/mannequin.glb: a smooth, stylised mannequin
(volume, shoulders, hips, mitt hands, no fingers) skinned to the canonical humanoid of
rt/motion/humanoid.cpp (the VRM / Unity bone names, metres, Y up, facing +Z, rest = T-pose with
identity local rotations), as glTF 2.0 binary. Made by the project; plain python3, no other
packages, and deterministic: the same script writes the same bytes.

    python3 scripts/make_stage_character.py [-o data/characters/mannequin.glb]

Every body part is a loft: elliptical rings along a straight axis of the T-pose, with a radius
profile and rounded caps. Weights go along each part's axis: a ring belongs to the bone whose span
it lies in, blended smoothly across each joint, so elbows, knees and the spine bend without creases.
"""
import argparse
import json
import math
import os
import struct
import tempfile

HIP = 0.93  # the reference humanoid's hip height (reference_humanoid's default)

# name, parent, rest direction, length as a fraction of the hip height: rt/motion/humanoid.cpp's table.
FOOT_DOWN, FOOT_FWD = 0.5, 0.866
BONES = [
    ("Hips", -1, (0, 1, 0), 0.11), ("Spine", 0, (0, 1, 0), 0.13), ("Chest", 1, (0, 1, 0), 0.13),
    ("UpperChest", 2, (0, 1, 0), 0.15), ("Neck", 3, (0, 1, 0), 0.10), ("Head", 4, (0, 1, 0), 0.22),
    ("LeftShoulder", 3, (1, 0, 0), 0.17), ("LeftUpperArm", 6, (1, 0, 0), 0.30),
    ("LeftLowerArm", 7, (1, 0, 0), 0.27), ("LeftHand", 8, (1, 0, 0), 0.19),
    ("RightShoulder", 3, (-1, 0, 0), 0.17), ("RightUpperArm", 10, (-1, 0, 0), 0.30),
    ("RightLowerArm", 11, (-1, 0, 0), 0.27), ("RightHand", 12, (-1, 0, 0), 0.19),
    ("LeftUpperLeg", 0, (0, -1, 0), 0.45), ("LeftLowerLeg", 14, (0, -1, 0), 0.44),
    ("LeftFoot", 15, (0, -FOOT_DOWN, FOOT_FWD), 0.16), ("LeftToes", 16, (0, 0, 1), 0.06),
    ("RightUpperLeg", 0, (0, -1, 0), 0.45), ("RightLowerLeg", 18, (0, -1, 0), 0.44),
    ("RightFoot", 19, (0, -FOOT_DOWN, FOOT_FWD), 0.16), ("RightToes", 20, (0, 0, 1), 0.06),
]
B = {name: i for i, (name, *_rest) in enumerate(BONES)}


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def mul(a, k):
    return tuple(x * k for x in a)


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    n = math.sqrt(dot(a, a))
    return mul(a, 1.0 / n) if n > 0 else a


def rest_offsets():
    """Local offsets as reference_humanoid() builds them (legs and shoulders branch to the sides)."""
    off = []
    for i, (name, parent, _d, _l) in enumerate(BONES):
        if parent < 0:
            o = (0.0, HIP, 0.0)
        else:
            pd, pl = BONES[parent][2], BONES[parent][3]
            o = mul(norm(pd), pl * HIP)
        if name in ("LeftUpperLeg", "RightUpperLeg"):
            o = (0.09 * HIP if name.startswith("Left") else -0.09 * HIP, 0.0, 0.0)
        if name in ("LeftShoulder", "RightShoulder"):
            o = (0.02 * HIP if name.startswith("Left") else -0.02 * HIP, 0.13 * HIP, 0.0)
        off.append(o)
    return off


OFFSETS = rest_offsets()


def world_positions():
    pos = []
    for i, (_n, parent, _d, _l) in enumerate(BONES):
        pos.append(OFFSETS[i] if parent < 0 else add(pos[parent], OFFSETS[i]))
    return pos


P = world_positions()


def smoothstep(e0, e1, x):
    t = min(1.0, max(0.0, (x - e0) / (e1 - e0)))
    return t * t * (3 - 2 * t)


def interp(profile, s):
    """Catmull-Rom through the profile's control points (s, values...), clamped at the ends."""
    if s <= profile[0][0]:
        return profile[0][1:]
    if s >= profile[-1][0]:
        return profile[-1][1:]
    for k in range(len(profile) - 1):
        if profile[k][0] <= s <= profile[k + 1][0]:
            break
    p1, p2 = profile[k], profile[k + 1]
    p0 = profile[k - 1] if k > 0 else p1
    p3 = profile[k + 2] if k + 2 < len(profile) else p2
    t = (s - p1[0]) / (p2[0] - p1[0])
    out = []
    for c in range(1, len(p1)):
        a, b, cc, d = p0[c], p1[c], p2[c], p3[c]
        out.append(0.5 * ((2 * b) + (-a + cc) * t + (2 * a - 5 * b + 4 * cc - d) * t * t + (-a + 3 * b - 3 * cc + d) * t * t * t))
    return tuple(out)


class Mesh:
    def __init__(self):
        self.pos, self.weights, self.tris = [], [], []

    def loft(self, start, end, up, profile, chain, rings, segments, cap0, cap1):
        """A closed tube from `start` to `end`. `profile`: (s, ru, rv, cu, cv) in metres along the axis
        (ru across `up`'s perpendicular, rv along `up`, cu/cv the centre's offset), covering
        [cap0, L - cap1]; the caps round it off over cap0 and cap1. `chain`: (s, bone, blend) knots:
        from knot k's s on the vertex belongs to its bone, blended over +-blend around s."""
        axis = sub(end, start)
        length = math.sqrt(dot(axis, axis))
        d = norm(axis)
        v = norm(sub(up, mul(d, dot(up, d))))
        u = cross(v, d)
        base = len(self.pos)
        # Rings: a quarter circle of them on each cap (uniform in angle, so the caps are round), the rest
        # evenly along the body of the part.
        kc, mid = 4, rings - 8
        ring_s = [cap0 * (1 - math.cos(math.pi / 2 * i / kc)) for i in range(kc)]
        ring_s += [cap0 + (length - cap0 - cap1) * i / mid for i in range(mid + 1)]
        ring_s += [length - cap1 * (1 - math.cos(math.pi / 2 * i / kc)) for i in range(kc - 1, -1, -1)]
        for s in ring_s:
            ru, rv, cu, cv = interp(profile, min(max(s, cap0), length - cap1))
            k = 1.0
            if s < cap0:
                k = math.sqrt(max(0.0, 1 - ((cap0 - s) / cap0) ** 2))
            elif s > length - cap1:
                k = math.sqrt(max(0.0, 1 - ((s - (length - cap1)) / cap1) ** 2))
            centre = add(add(start, mul(d, s)), add(mul(u, cu), mul(v, cv)))
            w = chain_weights(chain, s)
            for j in range(segments):
                a = 2 * math.pi * j / segments
                p = add(centre, add(mul(u, k * ru * math.cos(a)), mul(v, k * rv * math.sin(a))))
                self.pos.append(p)
                self.weights.append(w)
        for i in range(rings):
            for j in range(segments):
                a = base + i * segments + j
                b = base + i * segments + (j + 1) % segments
                c = a + segments
                e = b + segments
                self.tris += [(a, b, c), (b, e, c)]  # counter-clockwise seen from outside

    def normals(self):
        acc = [[0.0, 0.0, 0.0] for _ in self.pos]
        for a, b, c in self.tris:
            n = cross(sub(self.pos[b], self.pos[a]), sub(self.pos[c], self.pos[a]))
            for i in (a, b, c):
                acc[i][0] += n[0]
                acc[i][1] += n[1]
                acc[i][2] += n[2]
        return [norm(tuple(n)) if dot(n, n) > 0 else (0.0, 1.0, 0.0) for n in acc]


def chain_weights(chain, s):
    """Weights along a part: knot k's bone from its s on, blended linearly-smooth over its blend width."""
    w = {chain[0][1]: 1.0}
    for s_k, bone, blend in chain[1:]:
        a = smoothstep(s_k - blend, s_k + blend, s)
        w = {b: x * (1 - a) for b, x in w.items()}
        w[bone] = w.get(bone, 0.0) + a
    w = {b: x for b, x in w.items() if x > 1e-3}
    top = sorted(w.items(), key=lambda kv: -kv[1])[:4]
    total = sum(x for _b, x in top)
    return [(b, x / total) for b, x in top]


def build():
    m = Mesh()
    y = lambda name: P[B[name]][1]
    hips, spine, chest, upper, neck, head = (y(n) for n in ("Hips", "Spine", "Chest", "UpperChest", "Neck", "Head"))
    # Torso: pelvis to the base of the neck; wide at the hips and shoulders, a waist between, deeper at
    # the chest, the chest a little forward.
    bottom, top = 0.80, 1.445
    torso = [(s - bottom, ru, rv, 0.0, cv) for s, ru, rv, cv in [
        (0.84, 0.150, 0.105, 0.0), (0.93, 0.168, 0.112, -0.005), (1.00, 0.150, 0.100, -0.003), (1.07, 0.132, 0.092, 0.0),
        (1.15, 0.142, 0.100, 0.008), (1.24, 0.160, 0.108, 0.012), (1.32, 0.180, 0.100, 0.006), (1.38, 0.186, 0.085, 0.0),
        (1.415, 0.150, 0.068, 0.0)]]
    # The loft's `up` is +Z here, so ru is the width (x) and rv the depth (z).
    torso_chain = [(0.0, B["Hips"], 0), (spine - bottom, B["Spine"], 0.05), (chest - bottom, B["Chest"], 0.05),
                   (upper - bottom, B["UpperChest"], 0.05), (neck - bottom + 0.02, B["Neck"], 0.02)]
    m.loft((0, bottom, 0), (0, top, 0), (0, 0, 1), torso, torso_chain, 22, 24, 0.04, 0.03)
    # Neck and head: an egg, the chin narrower than the crown, a touch forward.
    nb, nt = 1.37, 1.56
    m.loft((0, nb, -0.005), (0, nt, -0.005), (0, 0, 1), [(s - nb, r, r * 0.95, 0, 0) for s, r in [(1.40, 0.052), (1.47, 0.048), (1.53, 0.05)]],
           [(0.0, B["UpperChest"], 0), (neck - nb, B["Neck"], 0.025), (head - nb + 0.02, B["Head"], 0.02)], 10, 14, 0.02, 0.02)
    hb, ht = 1.49, 1.735
    m.loft((0, hb, 0.012), (0, ht, 0.0), (0, 0, 1), [(s - hb, ru, rv, 0, cv) for s, ru, rv, cv in [
        (1.54, 0.066, 0.075, 0.012), (1.60, 0.082, 0.095, 0.004), (1.66, 0.088, 0.100, -0.004), (1.70, 0.080, 0.092, -0.008)]],
           [(0.0, B["Head"], 0)], 16, 20, 0.05, 0.035)
    for side, sx in (("Left", 1.0), ("Right", -1.0)):
        sh, ua, la, hand = (P[B[side + n]] for n in ("Shoulder", "UpperArm", "LowerArm", "Hand"))
        x0, x1 = 0.06, hand[0] * sx + 0.012
        arm = [(x - x0, ru, rv, 0, 0) for x, ru, rv in [
            (0.10, 0.056, 0.060), (0.165, 0.060, 0.062), (0.24, 0.050, 0.052), (0.34, 0.044, 0.046), (0.43, 0.037, 0.039),
            (0.50, 0.040, 0.042), (0.60, 0.035, 0.034), (0.68, 0.029, 0.026)]]
        arm_chain = [(0.0, B[side + "Shoulder"], 0), (ua[0] * sx - x0, B[side + "UpperArm"], 0.05),
                     (la[0] * sx - x0, B[side + "LowerArm"], 0.04), (hand[0] * sx - x0, B[side + "Hand"], 0.02)]
        # Rings across the arm: `up` +Y, so ru is the front-back thickness and rv the vertical one.
        m.loft((sx * x0, sh[1] - 0.008, 0), (sx * x1, hand[1], 0), (0, 1, 0), arm, arm_chain, 24, 14, 0.05, 0.02)
        # A mitt: flat, wider than thick, the thumb side forward; and a thumb.
        h0, h1 = hand[0] * sx - 0.01, hand[0] * sx + 0.175
        m.loft((sx * h0, hand[1], 0.004), (sx * h1, hand[1] - 0.004, 0.004), (0, 1, 0),
               [(s, ru, rv, 0, 0) for s, ru, rv in [(0.03, 0.040, 0.022), (0.08, 0.048, 0.020), (0.13, 0.044, 0.017)]],
               [(0.0, B[side + "LowerArm"], 0), (0.012, B[side + "Hand"], 0.012)], 12, 12, 0.03, 0.045)
        t0 = (sx * (hand[0] * sx + 0.025), hand[1] - 0.006, 0.032)
        t1 = (sx * (hand[0] * sx + 0.085), hand[1] - 0.012, 0.062)
        m.loft(t0, t1, (0, 1, 0), [(s, 0.015, 0.013, 0, 0) for s in (0.015, 0.04)], [(0.0, B[side + "Hand"], 0)], 12, 10, 0.015, 0.015)
        # Leg: hip socket (inside the pelvis) to the ankle, thigh, knee, calf.
        ul, ll, ft, toes = (P[B[side + n]] for n in ("UpperLeg", "LowerLeg", "Foot", "Toes"))
        y0, y1 = 1.00, ft[1] - 0.035
        leg = [(y0 - yy, r, r * rz, 0.0, cz) for yy, r, rz, cz in [
            (0.95, 0.086, 1.0, 0.0), (0.85, 0.080, 1.0, 0.004), (0.70, 0.066, 1.0, 0.004), (0.56, 0.050, 1.0, 0.0),
            (0.50, 0.049, 1.0, 0.0), (0.40, 0.056, 1.05, -0.01), (0.26, 0.043, 1.0, -0.004), (0.13, 0.034, 1.0, 0.0)]]
        leg_chain = [(0.0, B["Hips"], 0), (y0 - ul[1], B[side + "UpperLeg"], 0.06), (y0 - ll[1], B[side + "LowerLeg"], 0.04),
                     (y0 - ft[1], B[side + "Foot"], 0.025)]
        # The leg's loft axis runs downwards; `up` +Z makes ru the width and rv the depth.
        m.loft((ul[0], y0, 0), (ul[0], y1, 0), (0, 0, 1), leg, leg_chain, 24, 14, 0.06, 0.03)
        # Foot: heel to toe tip along +Z, the sole flat on the floor (centre height = half height).
        z0, z1 = -0.075, toes[2] + 0.07
        foot = [(z - z0, ru, rv, 0.0, rv) for z, ru, rv in [
            (-0.04, 0.036, 0.048), (0.0, 0.040, 0.058), (0.06, 0.046, 0.044), (0.12, 0.048, 0.028), (0.16, 0.044, 0.022)]]
        foot_chain = [(0.0, B[side + "Foot"], 0), (toes[2] - z0, B[side + "Toes"], 0.025)]
        # `up` +Y: ru is the width, rv the height; the axis runs along the floor and each ring's centre is
        # raised by its half height, so the sole lies flat at y 0.
        m.loft((ul[0], 0.0, z0), (ul[0], 0.0, z1), (0, 1, 0), foot, foot_chain, 16, 14, 0.035, 0.035)
    return m


def pad4(b, fill=b"\0"):
    return b + fill * ((4 - len(b) % 4) % 4)


def write_glb(m, path):
    nrm = m.normals()
    n = len(m.pos)
    pos_b = b"".join(struct.pack("<3f", *p) for p in m.pos)
    nrm_b = b"".join(struct.pack("<3f", *v) for v in nrm)
    jnt_b, wgt_b = b"", b""
    for w in m.weights:
        w = list(w) + [(0, 0.0)] * (4 - len(w))
        jnt_b += struct.pack("<4B", *[b for b, _x in w])
        wgt_b += struct.pack("<4f", *[x for _b, x in w])
    idx_b = b"".join(struct.pack("<3H", *t) for t in m.tris)
    # Inverse bind matrices: the rest has no rotations, so each is a translation by minus the joint's
    # world position (column-major).
    ibm_b = b"".join(struct.pack("<16f", 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -p[0], -p[1], -p[2], 1) for p in P)
    blobs = [pos_b, nrm_b, jnt_b, wgt_b, idx_b, ibm_b]
    views, offset, binary = [], 0, b""
    for i, blob in enumerate(blobs):
        v = {"buffer": 0, "byteOffset": offset, "byteLength": len(blob)}
        if i < 4:
            v["target"] = 34962
        elif i == 4:
            v["target"] = 34963
        views.append(v)
        binary += pad4(blob)
        offset = len(binary)
    lo = [min(p[k] for p in m.pos) for k in range(3)]
    hi = [max(p[k] for p in m.pos) for k in range(3)]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
        {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5121, "count": n, "type": "VEC4"},
        {"bufferView": 3, "componentType": 5126, "count": n, "type": "VEC4"},
        {"bufferView": 4, "componentType": 5123, "count": 3 * len(m.tris), "type": "SCALAR"},
        {"bufferView": 5, "componentType": 5126, "count": len(BONES), "type": "MAT4"},
    ]
    nodes = []
    for i, (name, parent, _d, _l) in enumerate(BONES):
        node = {"name": name, "translation": [round(c, 6) for c in OFFSETS[i]]}
        kids = [j for j, b in enumerate(BONES) if b[1] == i]
        if kids:
            node["children"] = kids
        nodes.append(node)
    mesh_node = len(nodes)
    nodes.append({"name": "Mannequin", "mesh": 0, "skin": 0})
    gltf = {
        "asset": {"version": "2.0", "generator": "d2m scripts/make_stage_character.py",
                  "copyright": "d2m project; GPL-3.0-or-later (see data/characters/LICENSE)"},
        "scene": 0,
        "scenes": [{"name": "d2m mannequin", "nodes": [0, mesh_node]}],
        "nodes": nodes,
        "skins": [{"name": "Humanoid", "joints": list(range(len(BONES))), "skeleton": 0, "inverseBindMatrices": 5}],
        "meshes": [{"name": "Mannequin", "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "JOINTS_0": 2, "WEIGHTS_0": 3}, "indices": 4, "material": 0}]}],
        # A warm, matt clay: it reads under a warm key light and takes the cool rim light on its edges.
        "materials": [{"name": "Clay", "pbrMetallicRoughness": {"baseColorFactor": [0.86, 0.56, 0.34, 1.0],
                                                                 "metallicFactor": 0.0, "roughnessFactor": 0.65}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    js = pad4(json.dumps(gltf, separators=(",", ":"), sort_keys=True).encode(), b" ")
    out = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(binary))
    out += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(binary), 0x004E4942) + binary
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
    with os.fdopen(fd, "wb") as f:
        f.write(out)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return n, len(m.tris), len(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default=os.path.join(os.path.dirname(__file__), "..", "data", "characters", "mannequin.glb"))
    a = ap.parse_args()
    n, t, size = write_glb(build(), a.output)
    print(f"make_stage_character: {n} vertices, {t} triangles, {size} bytes -> {a.output}")


if __name__ == "__main__":
    main()
