#!/usr/bin/env python3
"""Generate the environment and vehicle meshes in meshes/ (glTF 2.0 binary, .glb).

    python3 tools/make_meshes.py            # (re)write meshes/*.glb, print dimensions and counts
    python3 tools/make_meshes.py --check    # regenerate into a temporary folder, compare byte for
                                            # byte with meshes/, then check every committed file

Geometry is built in metres in the simulator's convention (z up) and stored in glTF's y-up
convention: (x, y, z)_zup -> (x, z, -y)_gltf, a proper rotation (+90 deg about x), applied to
positions and normals; no node carries a transform. A loader gets back z up with
(X, Y, Z)_gltf -> (X, -Z, Y)_zup. docs/meshes.md documents every mesh, its dimensions against the
vehicle's and the derivations of the checks below.

Only the Python standard library is used (struct packs float32 little-endian, json writes the
chunk with a fixed key order), so reruns are byte-identical. The check (--check) reads the files
back and asserts: every edge shared by exactly two triangles that traverse it in opposite
directions (closed, consistently oriented), except the documented open ends of the conduit and the
ground tile; every closed shell has positive signed volume (outward normals); vertex normals agree
with the winding; the tank's volume equals k_N V_profile (exact for a surface of revolution with
aligned rings) and the analytic volume within the derived discretisation bound; dimensions equal
the vehicle defaults in lib/morpheus/model/*.hpp.
"""
import argparse
import json
import math
import os
import pathlib
import re
import struct
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
GENERATOR = "morpheus-sim tools/make_meshes.py"

# ---- Dimensions (m, z up). docs/meshes.md quotes these. ----
VEHICLE = {  # defaults of lib/morpheus/model/vehicle.hpp, contact.hpp, camera.hpp
    "body_size": (0.30, 0.30, 0.10), "rotor_radius": 0.11, "rotor_thickness": 0.01,
    "rotor_offset": 0.03, "arm": 0.2, "rod_base_x": 0.15, "rod_radius": 0.005,
    "tip_x": 0.45, "tip_radius": 0.01, "camera_x": 0.15,
}
TANK = {"radius": 1.5, "bottom_z": 4.0, "wall_height": 3.0, "segments": 96, "dome_rings": 16,
        "leg_size": 0.2, "leg_offset": 0.8}   # hemispherical dome of the tank's radius
CONDUIT = {"run_length": 3.0, "run_width": 1.0, "run_height": 1.0,
           "shaft_x": 0.45, "shaft_y": 0.9, "shaft_height": 2.0}
# Lamp post: a surface of revolution about z, profile (r, z) from the axis at the foot to the apex.
LAMP_PROFILE = [(0.0, 0.0), (0.18, 0.0), (0.18, 0.25), (0.10, 0.35), (0.10, 4.0),
                (0.30, 4.10), (0.30, 4.20), (0.0, 4.45)]
LAMP_SEGMENTS = 32
GROUND = {"size": 20.0, "cells": 10}
CREASE_DEG = 40.0   # profile turns sharper than this get separate normals (flat-shaded edge)


def snap(v):
    """-0.0 -> 0.0 and cos(pi/2)-sized residues -> 0.0, so symmetric vertices are exact."""
    return 0.0 if abs(v) < 1e-12 else v + 0.0


class Part:
    """One named node: positions (z up, shared by index), triangles (a, b, c, smoothing group)."""

    def __init__(self, name):
        self.name = name
        self.pos = []
        self.index = {}
        self.tris = []
        self.groups = 0

    def vertex(self, p):
        key = tuple(snap(c) for c in p)
        if key not in self.index:
            self.index[key] = len(self.pos)
            self.pos.append(key)
        return self.index[key]

    def group(self):
        self.groups += 1
        return self.groups - 1

    def tri(self, a, b, c, g):
        self.tris.append((a, b, c, g))


def cyclic(axis):
    """Proper rotations taking a lathe's local (a, b, h), h the axis, to the part's frame."""
    return {"z": lambda a, b, h: (a, b, h), "x": lambda a, b, h: (h, a, b),
            "y": lambda a, b, h: (b, h, a)}[axis]


def profile_groups(part, profile, closed):
    """A smoothing group per profile segment; a new one where the profile turns > CREASE_DEG."""
    n = len(profile) if closed else len(profile) - 1
    dirs = []
    for s in range(n):
        (r0, h0), (r1, h1) = profile[s], profile[(s + 1) % len(profile)]
        dirs.append(math.atan2(h1 - h0, r1 - r0))
    groups = [part.group()]
    for s in range(1, n):
        turn = abs((dirs[s] - dirs[s - 1] + math.pi) % (2 * math.pi) - math.pi)
        groups.append(groups[-1] if turn < math.radians(CREASE_DEG) else part.group())
    return groups


def lathe(part, profile, segments, axis="z", closed=False):
    """Revolve a profile of (r, h) points about an axis. The profile runs counter-clockwise in the
    (r, h) half-plane (the solid on its left): from the axis at the low end outward and back to the
    axis at the high end, or a closed loop (a ring). Points with r = 0 are poles. Rings are aligned
    (vertex j at angle 2 pi j / segments on every ring), so each band is a frustum of a regular
    polygonal pyramid with planar trapezoid faces (the volume check relies on it)."""
    to_frame = cyclic(axis)
    rings = []
    for r, h in profile:
        if r == 0.0:
            rings.append([part.vertex(to_frame(0.0, 0.0, h))] * segments)
        else:
            rings.append([part.vertex(to_frame(r * math.cos(2 * math.pi * j / segments),
                                               r * math.sin(2 * math.pi * j / segments), h))
                          for j in range(segments)])
    groups = profile_groups(part, profile, closed)
    for s, g in enumerate(groups):
        k0, k1 = s, (s + 1) % len(profile)
        lo, hi = rings[k0], rings[k1]
        for j in range(segments):
            jn = (j + 1) % segments
            if profile[k0][0] != 0.0:   # edge along +phi first, then along the profile: outward
                part.tri(lo[j], lo[jn], hi[jn], g)
            if profile[k1][0] != 0.0:
                part.tri(lo[j], hi[jn], hi[j], g)


def box(part, lo, hi, transform=lambda p: p):
    """An axis-aligned box [lo, hi] (optionally rigidly transformed), outward counter-clockwise."""
    c = [part.vertex(transform((hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1],
                                hi[2] if i & 4 else lo[2]))) for i in range(8)]
    for quad in ((0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)):
        g = part.group()
        part.tri(c[quad[0]], c[quad[1]], c[quad[2]], g)
        part.tri(c[quad[0]], c[quad[2]], c[quad[3]], g)


def fan(part, points, apex=0):
    """A planar convex polygon given counter-clockwise seen from its normal side, fanned from
    `apex`, a corner that lies on no subdivided side (so no triangle is degenerate)."""
    idx = [part.vertex(p) for p in points]
    idx = idx[apex:] + idx[:apex]
    g = part.group()
    for k in range(1, len(idx) - 1):
        part.tri(idx[0], idx[k], idx[k + 1], g)


# ---- The environment ----

def tank_profile():
    t = TANK
    r, z0, z1, m = t["radius"], t["bottom_z"], t["bottom_z"] + t["wall_height"], t["dome_rings"]
    prof = [(0.0, z0), (r, z0), (r, z1)]
    for i in range(1, m):
        a = 0.5 * math.pi * i / m
        prof.append((r * math.cos(a), z1 + r * math.sin(a)))
    prof.append((0.0, z1 + r))
    return prof


def water_tower():
    t = TANK
    tank = Part("tank")
    lathe(tank, tank_profile(), t["segments"])
    parts = [tank]
    h, d = t["leg_size"] / 2, t["leg_offset"]
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1))):
        leg = Part("leg_%d" % (i + 1))
        box(leg, (sx * d - h, sy * d - h, 0.0), (sx * d + h, sy * d + h, t["bottom_z"]))
        parts.append(leg)
    return parts


def conduit():
    """Inner surface (normals into the free space), open at x = 0 and at the shaft's top."""
    c = CONDUIT
    L, w, H = c["run_length"], c["run_width"] / 2, c["run_height"]
    xs, b, top = L - c["shaft_x"], c["shaft_y"] / 2, c["run_height"] + c["shaft_height"]
    p = Part("conduit")
    fan(p, [(0, -w, 0), (L, -w, 0), (L, w, 0), (0, w, 0)])                         # floor, +z
    fan(p, [(L, -w, 0), (0, -w, 0), (0, -w, H), (xs, -w, H), (L, -w, H)], apex=0)  # y = -w, +y
    fan(p, [(0, w, 0), (L, w, 0), (L, w, H), (xs, w, H), (0, w, H)], apex=1)       # y = +w, -y
    fan(p, [(L, w, 0), (L, -w, 0), (L, -w, H), (L, -b, H), (L, b, H), (L, w, H)], apex=0)  # end, -x
    fan(p, [(L, b, H), (L, -b, H), (L, -b, top), (L, b, top)])                      # shaft x = L
    fan(p, [(0, -w, H), (0, w, H), (xs, w, H), (xs, b, H), (xs, -b, H), (xs, -w, H)], apex=0)  # ceiling
    fan(p, [(xs, w, H), (L, w, H), (L, b, H), (xs, b, H)])                          # ceiling ledge +y
    fan(p, [(xs, -b, H), (L, -b, H), (L, -w, H), (xs, -w, H)])                      # ceiling ledge -y
    fan(p, [(xs, -b, H), (xs, b, H), (xs, b, top), (xs, -b, top)])                  # shaft x = xs, +x
    fan(p, [(L, -b, H), (xs, -b, H), (xs, -b, top), (L, -b, top)])                  # shaft y = -b, +y
    fan(p, [(xs, b, H), (L, b, H), (L, b, top), (xs, b, top)])                      # shaft y = +b, -y
    return [p]


def lamp_post():
    p = Part("lamp_post")
    lathe(p, LAMP_PROFILE, LAMP_SEGMENTS)
    return [p]


def ground():
    g = GROUND
    p = Part("ground")
    n, half = g["cells"], g["size"] / 2
    grp = p.group()
    v = [[p.vertex((-half + g["size"] * i / n, -half + g["size"] * j / n, 0.0))
          for j in range(n + 1)] for i in range(n + 1)]
    for i in range(n):
        for j in range(n):
            p.tri(v[i][j], v[i + 1][j], v[i + 1][j + 1], grp)
            p.tri(v[i][j], v[i + 1][j + 1], v[i][j + 1], grp)
    return [p]


# ---- The vehicle's parts (origin at each part's joint) ----

def body():
    sx, sy, sz = (s / 2 for s in VEHICLE["body_size"])
    hull = Part("hull")
    box(hull, (-sx, -sy, -sz), (sx, sy, sz))
    parts = [hull]
    for i, (cx, cy) in enumerate(((1, 1), (1, -1), (-1, -1), (-1, 1))):
        arm = Part("arm_%d" % (i + 1))   # a cosmetic strut along the diagonal toward gimbal i
        ang = math.atan2(cy, cx)
        ca, sa = math.cos(ang), math.sin(ang)
        box(arm, (0.19, -0.01, -0.005), (VEHICLE["arm"] * math.sqrt(2) - 0.052, 0.01, 0.005),
            lambda q, ca=ca, sa=sa: (ca * q[0] - sa * q[1], sa * q[0] + ca * q[1], q[2]))
        parts.append(arm)
    return parts


def ring(part, r_in, r_out, half_t, segments):
    lathe(part, [(r_in, -half_t), (r_out, -half_t), (r_out, half_t), (r_in, half_t)], segments,
          closed=True)


def pin(part, axis, h0, h1, radius, segments=16):
    lathe(part, [(0.0, h0), (radius, h0), (radius, h1), (0.0, h1)], segments, axis=axis)


def gimbal_outer():
    """The alpha stage (turns about y_B): a ring in its x-y plane, pivot pins along +-y."""
    r = Part("ring")
    ring(r, 0.040, 0.048, 0.004, 48)
    pp, pm = Part("pin_+y"), Part("pin_-y")
    pin(pp, "y", 0.046, 0.058, 0.004)
    pin(pm, "y", -0.058, -0.046, 0.004)
    return [r, pp, pm]


def gimbal_inner():
    """The beta stage (turns about the alpha stage's x): a ring, pins along +-x, the motor hub
    along z (reaching both rotors' inner faces) and two spokes."""
    r = Part("ring")
    ring(r, 0.028, 0.036, 0.004, 48)
    pp, pm, hub = Part("pin_+x"), Part("pin_-x"), Part("hub")
    pin(pp, "x", 0.034, 0.040, 0.003)
    pin(pm, "x", -0.040, -0.034, 0.003)
    gap = VEHICLE["rotor_offset"] - VEHICLE["rotor_thickness"] / 2
    pin(hub, "z", -gap, gap, 0.012, 24)
    sp, sm = Part("spoke_+y"), Part("spoke_-y")
    box(sp, (-0.003, 0.010, -0.003), (0.003, 0.030, 0.003))
    box(sm, (-0.003, -0.030, -0.003), (0.003, -0.010, 0.003))
    return [r, pp, pm, hub, sp, sm]


def rotor():
    p = Part("disc")
    t = VEHICLE["rotor_thickness"] / 2
    pin(p, "z", -t, t, VEHICLE["rotor_radius"], 48)
    return [p]


def tool():
    """Rod and tip sphere as one surface of revolution about x_B, in B coordinates."""
    v = VEHICLE
    r, c, rr = v["tip_radius"], v["tip_x"], v["rod_radius"]
    phi_j = math.pi - math.asin(rr / r)   # where the rod meets the sphere (150 deg)
    steps = 10
    prof = [(0.0, v["rod_base_x"]), (rr, v["rod_base_x"]), (rr, c + r * math.cos(phi_j))]
    for k in range(1, steps):
        phi = phi_j * (1 - k / steps)
        prof.append((r * math.sin(phi), c + r * math.cos(phi)))
    prof.append((0.0, c + r))
    p = Part("tool")
    lathe(p, prof, 16, axis="x")
    return [p]


def camera():
    """Origin at the mount p_BC (the pinhole), optical axis +x, image up +z; the housing and the
    lens stand in front of the mount (cosmetic)."""
    h, lens = Part("housing"), Part("lens")
    box(h, (0.0, -0.02, -0.015), (0.02, 0.02, 0.015))
    pin(lens, "x", 0.018, 0.03, 0.008, 24)
    return [h, lens]


MESHES = {  # file: (builder, colour, double-sided, open surface)
    "water_tower.glb": (water_tower, (0.62, 0.66, 0.70, 1.0), False),
    "conduit.glb": (conduit, (0.55, 0.50, 0.45, 1.0), True),
    "lamp_post.glb": (lamp_post, (0.20, 0.22, 0.25, 1.0), False),
    "ground.glb": (ground, (0.35, 0.45, 0.30, 1.0), True),
    "body.glb": (body, (0.15, 0.15, 0.17, 1.0), False),
    "gimbal_outer.glb": (gimbal_outer, (0.80, 0.45, 0.10, 1.0), False),
    "gimbal_inner.glb": (gimbal_inner, (0.10, 0.45, 0.80, 1.0), False),
    "rotor.glb": (rotor, (0.85, 0.85, 0.85, 0.8), False),
    "tool.glb": (tool, (0.75, 0.10, 0.10, 1.0), False),
    "camera.glb": (camera, (0.05, 0.05, 0.05, 1.0), False),
}


# ---- glTF 2.0 binary writer ----

def zup_to_gltf(p):
    return (p[0], p[2], snap(-p[1]))


def gltf_to_zup(p):
    return (p[0], snap(-p[2]), p[1])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def split_vertices(part):
    """Output vertices: one per (position, smoothing group), normal = area-weighted mean of that
    group's face normals at the position."""
    key_index, keys, normals, tris = {}, [], [], []
    for a, b, c, g in part.tris:
        pa, pb, pc = (part.pos[i] for i in (a, b, c))
        n = cross(sub(pb, pa), sub(pc, pa))
        out = []
        for i in (a, b, c):
            k = (i, g)
            if k not in key_index:
                key_index[k] = len(keys)
                keys.append(k)
                normals.append([0.0, 0.0, 0.0])
            acc = normals[key_index[k]]
            for d in range(3):
                acc[d] += n[d]
            out.append(key_index[k])
        tris.append(out)
    pos, nrm = [], []
    for (i, _), n in zip(keys, normals):
        length = math.sqrt(dot(n, n))
        pos.append(zup_to_gltf(part.pos[i]))
        nrm.append(zup_to_gltf(tuple(c / length for c in n)))
    return pos, nrm, tris


class GlbWriter:
    def __init__(self):
        self.bin = bytearray()
        self.doc = {"accessors": [], "bufferViews": [], "meshes": [], "nodes": []}

    def view(self, data, target):
        self.bin += b"\0" * (-len(self.bin) % 4)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin),
                                        "byteLength": len(data), "target": target})
        self.bin += data
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, view, ctype, count, kind, bounds=None):
        acc = {"bufferView": view, "componentType": ctype, "count": count, "type": kind}
        if bounds:
            acc["min"], acc["max"] = bounds
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def add_part(self, part):
        pos, nrm, tris = split_vertices(part)
        fpos = [tuple(f32(c) for c in p) for p in pos]
        bounds = ([min(p[d] for p in fpos) for d in range(3)], [max(p[d] for p in fpos) for d in range(3)])
        a_pos = self.accessor(self.view(struct.pack("<%df" % (3 * len(pos)), *[c for p in pos for c in p]),
                                        34962), 5126, len(pos), "VEC3", bounds)
        a_nrm = self.accessor(self.view(struct.pack("<%df" % (3 * len(nrm)), *[c for n in nrm for c in n]),
                                        34962), 5126, len(nrm), "VEC3")
        wide = len(pos) >= 65535
        flat = [i for t in tris for i in t]
        a_idx = self.accessor(self.view(struct.pack("<%d%s" % (len(flat), "I" if wide else "H"), *flat),
                                        34963), 5125 if wide else 5123, len(flat), "SCALAR")
        self.doc["meshes"].append({"name": part.name, "primitives": [
            {"attributes": {"POSITION": a_pos, "NORMAL": a_nrm}, "indices": a_idx, "material": 0,
             "mode": 4}]})
        self.doc["nodes"].append({"name": part.name, "mesh": len(self.doc["meshes"]) - 1})

    def bytes(self, name, colour, double_sided, extras):
        self.bin += b"\0" * (-len(self.bin) % 4)
        doc = {"asset": {"version": "2.0", "generator": GENERATOR}, "scene": 0,
               "scenes": [{"name": name, "nodes": list(range(len(self.doc["nodes"]))),
                           "extras": extras}],
               "nodes": self.doc["nodes"], "meshes": self.doc["meshes"],
               "materials": [{"name": name, "doubleSided": double_sided, "pbrMetallicRoughness": {
                   "baseColorFactor": list(colour), "metallicFactor": 0.0, "roughnessFactor": 0.8}}],
               "accessors": self.doc["accessors"], "bufferViews": self.doc["bufferViews"],
               "buffers": [{"byteLength": len(self.bin)}]}
        if colour[3] < 1.0:
            doc["materials"][0]["alphaMode"] = "BLEND"
        js = json.dumps(doc, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        total = 12 + 8 + len(js) + 8 + len(self.bin)
        return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(js), b"JSON") + js
                + struct.pack("<I4s", len(self.bin), b"BIN\0") + bytes(self.bin))


def extras_for(file):
    """Dimensions stored in the scene's extras (documentation a loader or viewer can read)."""
    base = {"units": "m", "source_up": "z",
            "stored_as": "glTF y-up: (x, y, z)_zup -> (x, z, -y)_gltf; back: (X, Y, Z) -> (X, -Z, Y)"}
    if file == "water_tower.glb":
        base.update({"tank": dict(TANK, dome="hemisphere of the tank radius")})
    elif file == "conduit.glb":
        base.update({"conduit_inner": CONDUIT})
    elif file == "lamp_post.glb":
        base.update({"profile_r_z": [list(p) for p in LAMP_PROFILE], "segments": LAMP_SEGMENTS})
    elif file == "ground.glb":
        base.update(GROUND)
    return base


def build(file):
    builder, colour, double_sided = MESHES[file]
    parts = builder()
    w = GlbWriter()
    for p in parts:
        w.add_part(p)
    return w.bytes(pathlib.Path(file).stem, colour, double_sided, extras_for(file)), parts


def write_all(out_dir, verbose):
    out_dir.mkdir(parents=True, exist_ok=True)
    for file in MESHES:
        data, parts = build(file)
        (out_dir / file).write_bytes(data)
        if verbose:
            tris = sum(len(p.tris) for p in parts)
            print("%-17s %5d triangles %7d bytes  nodes: %s" % (file, tris, len(data),
                                                               ", ".join(p.name for p in parts)))


# ---- Reading back and checking (--check, and after every generation) ----

def read_glb(path):
    """Parse a .glb: returns [(node name, positions z up, normals z up, triangles)]."""
    data = pathlib.Path(path).read_bytes()
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF" or version != 2 or total != len(data):
        raise ValueError("%s: not a glTF 2.0 binary of its stated length" % path)
    jlen, jtype = struct.unpack_from("<I4s", data, 12)
    doc = json.loads(data[20:20 + jlen])
    blen, btype = struct.unpack_from("<I4s", data, 20 + jlen)
    if jtype != b"JSON" or btype != b"BIN\0":
        raise ValueError("%s: chunks are not JSON then BIN" % path)
    binary = data[28 + jlen:28 + jlen + blen]

    def accessor(i):
        a = doc["accessors"][i]
        view = doc["bufferViews"][a["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3}[a["type"]]
        fmt = {5126: "f", 5123: "H", 5125: "I"}[a["componentType"]]
        vals = struct.unpack_from("<%d%s" % (a["count"] * width, fmt), binary,
                                  view["byteOffset"] + a.get("byteOffset", 0))
        return [tuple(vals[k:k + width]) for k in range(0, len(vals), width)] if width > 1 else list(vals)

    parts = []
    for n in doc["scenes"][doc["scene"]]["nodes"]:
        node = doc["nodes"][n]
        for prim in doc["meshes"][node["mesh"]]["primitives"]:
            pos = [gltf_to_zup(p) for p in accessor(prim["attributes"]["POSITION"])]
            nrm = [gltf_to_zup(p) for p in accessor(prim["attributes"]["NORMAL"])]
            idx = accessor(prim["indices"])
            tris = [tuple(idx[k:k + 3]) for k in range(0, len(idx), 3)]
            parts.append((node["name"], pos, nrm, tris))
    return doc, parts


class Topology:
    """The triangles of some parts with vertices welded by exact (float32) position."""

    def __init__(self, parts):
        ids, self.pos, self.tris = {}, [], []
        for _, pos, _, tris in parts:
            for t in tris:
                w = []
                for i in t:
                    if pos[i] not in ids:
                        ids[pos[i]] = len(self.pos)
                        self.pos.append(pos[i])
                    w.append(ids[pos[i]])
                self.tris.append(tuple(w))
        self.directed = {}
        for t in self.tris:
            for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                self.directed[e] = self.directed.get(e, 0) + 1

    def problems(self):
        """Non-manifold or inconsistently oriented edges, degenerate triangles."""
        bad = ["edge %s traversed %d times in one direction" % (e, c)
               for e, c in self.directed.items() if c > 1]
        for t in self.tris:
            n = cross(sub(self.pos[t[1]], self.pos[t[0]]), sub(self.pos[t[2]], self.pos[t[0]]))
            if len(set(t)) < 3 or dot(n, n) == 0.0:
                bad.append("degenerate triangle %s" % (t,))
        return bad

    def boundary(self):
        """Edges used by one triangle only (the surface's open rims)."""
        return [e for e in self.directed if (e[1], e[0]) not in self.directed]

    def components(self):
        parent = list(range(len(self.pos)))

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i
        for t in self.tris:
            for i in t[1:]:
                parent[find(i)] = find(t[0])
        comps = {}
        for t in self.tris:
            comps.setdefault(find(t[0]), []).append(t)
        return list(comps.values())

    def volume(self, tris=None):
        return sum(dot(self.pos[a], cross(self.pos[b], self.pos[c])) for a, b, c in
                   (tris if tris is not None else self.tris)) / 6.0

    def area_centroid(self):
        area, moment = 0.0, [0.0, 0.0, 0.0]
        for a, b, c in self.tris:
            pa, pb, pc = self.pos[a], self.pos[b], self.pos[c]
            n = cross(sub(pb, pa), sub(pc, pa))
            s = 0.5 * math.sqrt(dot(n, n))
            area += s
            for d in range(3):
                moment[d] += s * (pa[d] + pb[d] + pc[d]) / 3.0
        return area, [m / area for m in moment]


def rounding_tolerance(area, coord_max):
    """Volume change from rounding every coordinate to float32: |dV| <= area * max|dx| * sqrt(3)."""
    half_ulp = 2.0 ** (math.floor(math.log2(coord_max)) - 24)
    return area * half_ulp * math.sqrt(3.0)


def check_normals(parts, fail):
    for name, pos, nrm, tris in parts:
        for n in nrm:
            if abs(dot(n, n) - 1.0) > 1e-6:
                fail("%s: normal %s not of unit length" % (name, n))
                return
        for t in tris:
            face = cross(sub(pos[t[1]], pos[t[0]]), sub(pos[t[2]], pos[t[0]]))
            if any(dot(face, nrm[i]) <= 0.0 for i in t):
                fail("%s: a vertex normal disagrees with the winding of triangle %s" % (name, t))
                return


def check_closed(file, topo, fail):
    for p in topo.problems()[:5]:
        fail("%s: %s" % (file, p))
    if topo.boundary():
        fail("%s: %d boundary edges, expected a closed surface" % (file, len(topo.boundary())))
    for comp in topo.components():
        if topo.volume(comp) <= 0.0:
            fail("%s: a shell of %d triangles has volume %.3g <= 0 (inward)" % (
                file, len(comp), topo.volume(comp)))


def tank_volumes():
    """Exact and discrete volumes of the tank (docs/meshes.md derives them):
    V_analytic = pi R^2 H + 2/3 pi R^3; V_profile = the solid of revolution of the polygonal profile
    (a sum of cone frustums); V_mesh = k_N V_profile, k_N = N sin(2 pi / N) / (2 pi), exactly; and
    0 < V_hemisphere - V_profile(dome) <= pi R^3 M (D - sin D), D = pi / (2 M) (Pappus on the M
    circular segments between the arc and its chords, their centroids within R of the axis)."""
    t = TANK
    r, n, m = t["radius"], t["segments"], t["dome_rings"]
    prof = tank_profile()
    v_prof = sum(math.pi * (h1 - h0) / 3 * (r0 * r0 + r0 * r1 + r1 * r1)
                 for (r0, h0), (r1, h1) in zip(prof, prof[1:]))
    v_analytic = math.pi * r * r * t["wall_height"] + 2.0 / 3.0 * math.pi * r ** 3
    k_n = n * math.sin(2 * math.pi / n) / (2 * math.pi)
    d = math.pi / (2 * m)
    bound = (1 - k_n) * v_analytic + math.pi * r ** 3 * m * (d - math.sin(d))
    return v_analytic, v_prof, k_n, bound


def check_water_tower(parts, fail, log):
    by_name = {p[0]: p for p in parts}
    tank = Topology([by_name["tank"]])
    v_an, v_prof, k_n, bound = tank_volumes()
    v = tank.volume()
    area, _ = tank.area_centroid()
    tol = rounding_tolerance(area, TANK["bottom_z"] + TANK["wall_height"] + TANK["radius"])
    if abs(v - k_n * v_prof) > tol:
        fail("water_tower: tank volume %.9f != k_N V_profile %.9f (tol %.2g)" % (v, k_n * v_prof, tol))
    if not 0.0 < v_an - v <= bound + tol:
        fail("water_tower: V_analytic - V_mesh = %.6g outside (0, %.6g]" % (v_an - v, bound))
    r_max = max(math.hypot(p[0], p[1]) for p in tank.pos)
    if abs(r_max - TANK["radius"]) > 1e-6:
        fail("water_tower: tank radius %.9f" % r_max)
    z = [p[2] for p in tank.pos]
    if (min(z), max(z)) != (TANK["bottom_z"], TANK["bottom_z"] + TANK["wall_height"] + TANK["radius"]):
        fail("water_tower: tank z range %s" % ((min(z), max(z)),))
    leg_v = TANK["leg_size"] ** 2 * TANK["bottom_z"]
    for i in range(1, 5):
        lv = Topology([by_name["leg_%d" % i]]).volume()
        if abs(lv - leg_v) > 1e-6:
            fail("water_tower: leg_%d volume %.9f != %.9f" % (i, lv, leg_v))
    log("water_tower: tank V_mesh %.6f m^3, k_N V_profile %.6f, V_analytic %.6f; "
        "V_analytic - V_mesh %.4g m^3 (%.3g relative) <= bound %.4g" % (
            v, k_n * v_prof, v_an, v_an - v, (v_an - v) / v_an, bound))


def conduit_free(p):
    """Inside the conduit's free space (the run or the shaft), open ends included."""
    c = CONDUIT
    w, b = c["run_width"] / 2, c["shaft_y"] / 2
    run = 0 <= p[0] < c["run_length"] and abs(p[1]) < w and 0 < p[2] < c["run_height"]
    shaft = (c["run_length"] - c["shaft_x"] < p[0] < c["run_length"] and abs(p[1]) < b
             and c["run_height"] <= p[2] <= c["run_height"] + c["shaft_height"])
    return run or shaft


def check_conduit(parts, fail, log):
    c = CONDUIT
    topo = Topology(parts)
    for p in topo.problems()[:5]:
        fail("conduit: %s" % p)
    top = c["run_height"] + c["shaft_height"]
    rims = {"entry": 0.0, "top": 0.0}
    for a, b in topo.boundary():
        pa, pb = topo.pos[a], topo.pos[b]
        length = math.sqrt(dot(sub(pb, pa), sub(pb, pa)))
        if pa[0] == pb[0] == 0.0:
            rims["entry"] += length
        elif pa[2] == pb[2] == top:
            rims["top"] += length
        else:
            fail("conduit: boundary edge %s-%s on neither open end" % (pa, pb))
    want = {"entry": 2 * (c["run_width"] + c["run_height"]), "top": 2 * (c["shaft_x"] + c["shaft_y"])}
    for k in rims:
        if abs(rims[k] - want[k]) > 1e-6:
            fail("conduit: %s rim %.6f m long, expected %.6f" % (k, rims[k], want[k]))
    for t in topo.tris:
        pa, pb, pc = (topo.pos[i] for i in t)
        n = cross(sub(pb, pa), sub(pc, pa))
        ln = math.sqrt(dot(n, n))
        probe = tuple((pa[d] + pb[d] + pc[d]) / 3 + 1e-3 * n[d] / ln for d in range(3))
        if not conduit_free(probe):
            fail("conduit: triangle %s faces away from the free space" % (t,))
    log("conduit: open rims entry %.3f m, top %.3f m; all %d triangles face the free space" % (
        rims["entry"], rims["top"], len(topo.tris)))


def lamp_centroid_smooth():
    """Area centroid height of the smooth surface of revolution of LAMP_PROFILE, the mean
    absolute deviation of the bands' centroid heights, and the bands' heights."""
    bands = []
    for (r0, z0), (r1, z1) in zip(LAMP_PROFILE, LAMP_PROFILE[1:]):
        area = math.pi * (r0 + r1) * math.hypot(r1 - r0, z1 - z0)
        bands.append((area, z0 + (z1 - z0) * (r0 + 2 * r1) / (3 * (r0 + r1))))
    total = sum(a for a, _ in bands)
    zbar = sum(a * z for a, z in bands) / total
    return zbar, sum(a * abs(z - zbar) for a, z in bands) / total


def check_lamp_post(parts, fail, log):
    topo = Topology(parts)
    check_closed("lamp_post", topo, fail)
    area, cen = topo.area_centroid()
    zbar, dev = lamp_centroid_smooth()
    eps = 1 - math.cos(math.pi / LAMP_SEGMENTS)
    bound = eps / (1 - eps) * dev
    if abs(cen[0]) > 1e-6 or abs(cen[1]) > 1e-6 or abs(cen[2] - zbar) > bound:
        fail("lamp_post: area centroid %s, smooth surface's z %.6f (bound %.3g)" % (cen, zbar, bound))
    log("lamp_post: area %.6f m^2, area centroid (%.2g, %.2g, %.6f) m; smooth surface z %.6f "
        "(|difference| %.3g <= bound %.3g)" % (area, cen[0], cen[1], cen[2], zbar,
                                                abs(cen[2] - zbar), bound))


def check_ground(parts, fail, log):
    topo = Topology(parts)
    for p in topo.problems()[:5]:
        fail("ground: %s" % p)
    half = GROUND["size"] / 2
    rim = 0.0
    for a, b in topo.boundary():
        pa, pb = topo.pos[a], topo.pos[b]
        if not ((abs(pa[0]) == abs(pb[0]) == half and pa[0] == pb[0]) or
                (abs(pa[1]) == abs(pb[1]) == half and pa[1] == pb[1])):
            fail("ground: boundary edge %s-%s not on the perimeter" % (pa, pb))
        rim += math.sqrt(dot(sub(pb, pa), sub(pb, pa)))
    if abs(rim - 4 * GROUND["size"]) > 1e-6 or any(p[2] != 0.0 for p in topo.pos):
        fail("ground: perimeter %.6f m or a vertex off z = 0" % rim)
    if any(cross(sub(topo.pos[b], topo.pos[a]), sub(topo.pos[c], topo.pos[a]))[2] <= 0
           for a, b, c in topo.tris):
        fail("ground: a triangle not facing +z")
    log("ground: %d triangles, perimeter %.1f m, all facing +z" % (len(topo.tris), rim))


def bounds(parts):
    pts = [p for part in parts for p in part[1]]
    return [min(p[d] for p in pts) for d in range(3)], [max(p[d] for p in pts) for d in range(3)]


def near(a, b, tol=1e-7):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def check_vehicle_part(file, parts, fail, log):
    v = VEHICLE
    topo = Topology(parts)
    check_closed(file, topo, fail)
    by_name = {p[0]: p for p in parts}
    if file == "body.glb":
        lo, hi = bounds([by_name["hull"]])
        if not near(hi, [s / 2 for s in v["body_size"]]) or not near(lo, [-s / 2 for s in v["body_size"]]):
            fail("body: hull bounds %s %s" % (lo, hi))
    elif file == "rotor.glb":
        lo, hi = bounds(parts)
        r = max(math.hypot(p[0], p[1]) for p in parts[0][1])
        if abs(r - v["rotor_radius"]) > 1e-7 or not near([lo[2], hi[2]],
                                                        [-v["rotor_thickness"] / 2, v["rotor_thickness"] / 2]):
            fail("rotor: radius %.9f, z %s..%s" % (r, lo[2], hi[2]))
    elif file == "tool.glb":
        lo, hi = bounds(parts)
        r_tip = max(math.hypot(p[1], p[2]) for p in parts[0][1])
        r_rod = max(math.hypot(p[1], p[2]) for p in parts[0][1] if p[0] < v["tip_x"] - v["tip_radius"])
        if (not near([lo[0], hi[0]], [v["rod_base_x"], v["tip_x"] + v["tip_radius"]])
                or abs(r_tip - v["tip_radius"]) > 1e-7 or abs(r_rod - v["rod_radius"]) > 1e-7):
            fail("tool: x %s..%s, tip radius %.9f, rod radius %.9f" % (lo[0], hi[0], r_tip, r_rod))
    lo, hi = bounds(parts)
    log("%s: %d triangles, %d shells, bounds (%.4f, %.4f, %.4f)..(%.4f, %.4f, %.4f) m" % (
        file, len(topo.tris), len(topo.components()), *lo, *hi))


def header_number(text, pattern):
    m = re.search(pattern, text)
    return [float(x) for x in m.group(1).split(",")] if m else None


def check_vehicle_defaults(fail):
    """VEHICLE must equal the defaults in the model's headers (the meshes follow the vehicle)."""
    model = ROOT / "lib" / "morpheus" / "model"
    try:
        text = "".join((model / h).read_text() for h in ("vehicle.hpp", "contact.hpp", "camera.hpp"))
    except OSError as err:
        fail("vehicle defaults: %s" % err)
        return
    v = VEHICLE
    num = r"\s*=\s*([-0-9.e+]+);"
    vec = r"\s*=\s*Eigen::Vector3d\(([^)]*)\)"
    want = {r"body_size" + vec: list(v["body_size"]), r"rotor_radius" + num: [v["rotor_radius"]],
            r"rotor_thickness" + num: [v["rotor_thickness"]], r"rotor_offset" + num: [v["rotor_offset"]],
            r"rod_base_B" + vec: [v["rod_base_x"], 0, 0], r"rod_radius" + num: [v["rod_radius"]],
            r"p_BT" + vec: [v["tip_x"], 0, 0], r"tip_radius" + num: [v["tip_radius"]],
            r"p_BC" + vec: [v["camera_x"], 0, 0],
            r"arm_positions = \{\s*Eigen::Vector3d\(([^)]*)\)": [v["arm"], v["arm"], 0]}
    for pattern, value in want.items():
        got = header_number(text, pattern)
        if got is None or not near(got, value, 1e-12):
            fail("vehicle defaults: %s is %s in the headers, %s here" % (pattern.split("\\")[0], got, value))


def check_files(mesh_dir, log):
    failures = []
    fail = failures.append
    check_vehicle_defaults(fail)
    for file in MESHES:
        try:
            _, parts = read_glb(mesh_dir / file)
        except (OSError, ValueError, KeyError) as err:
            fail("%s: %s" % (file, err))
            continue
        check_normals(parts, fail)
        {"water_tower.glb": lambda: (check_closed(file, Topology(parts), fail),
                                     check_water_tower(parts, fail, log)),
         "conduit.glb": lambda: check_conduit(parts, fail, log),
         "lamp_post.glb": lambda: check_lamp_post(parts, fail, log),
         "ground.glb": lambda: check_ground(parts, fail, log),
         }.get(file, lambda: check_vehicle_part(file, parts, fail, log))()
    return failures


def print_dimensions():
    t, c = TANK, CONDUIT
    r, n = t["radius"], t["segments"]
    print("tank: radius %.3f m, wall z %.3f..%.3f m, hemispherical dome to z %.3f m, %d segments: "
          "chord error r (1 - cos(pi/N)) = %.4f mm; dome profile %d segments: %.4f mm" % (
              r, t["bottom_z"], t["bottom_z"] + t["wall_height"], t["bottom_z"] + t["wall_height"] + r,
              n, 1e3 * r * (1 - math.cos(math.pi / n)), t["dome_rings"],
              1e3 * r * (1 - math.cos(math.pi / (4 * t["dome_rings"])))))
    print("conduit inner: run x 0..%.3f, y +-%.3f, z 0..%.3f m; shaft x %.3f..%.3f, y +-%.3f, "
          "z %.3f..%.3f m" % (c["run_length"], c["run_width"] / 2, c["run_height"],
                              c["run_length"] - c["shaft_x"], c["run_length"], c["shaft_y"] / 2,
                              c["run_height"], c["run_height"] + c["shaft_height"]))
    print("lamp post: %d segments, chord error at r = 0.10 m: %.4f mm, at r = 0.30 m: %.4f mm" % (
        LAMP_SEGMENTS, 1e2 * (1 - math.cos(math.pi / LAMP_SEGMENTS)),
        3e2 * (1 - math.cos(math.pi / LAMP_SEGMENTS))))
    print("rotor disc: chord error %.4f mm; tool rod %.4f mm, tip %.4f mm" % (
        1e3 * VEHICLE["rotor_radius"] * (1 - math.cos(math.pi / 48)),
        1e3 * VEHICLE["rod_radius"] * (1 - math.cos(math.pi / 16)),
        1e3 * VEHICLE["tip_radius"] * (1 - math.cos(math.pi / 16))))


def regenerate_and_compare(mesh_dir):
    """Regenerate into a temporary folder; every file must equal the committed one byte for byte."""
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        write_all(pathlib.Path(tmp), verbose=False)
        for file in MESHES:
            fresh, committed = pathlib.Path(tmp) / file, mesh_dir / file
            if not committed.exists():
                problems.append("%s: missing from %s" % (file, mesh_dir))
            elif committed.read_bytes() != fresh.read_bytes():
                problems.append("%s: differs from what the generator makes (rerun it)" % file)
    for stale in sorted(set(p.name for p in mesh_dir.glob("*.glb")) - set(MESHES)):
        problems.append("%s: in %s but not made by the generator" % (stale, mesh_dir))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "meshes",
                    help="output folder (default: the repository's meshes/)")
    ap.add_argument("--check", action="store_true",
                    help="regenerate into a temporary folder, compare with --out byte for byte, "
                         "check every file; write nothing")
    args = ap.parse_args()
    failures = []
    if args.check:
        failures += regenerate_and_compare(args.out)
    else:
        write_all(args.out, verbose=True)
        print_dimensions()
    failures += check_files(args.out, print)
    for f in failures:
        print("FAIL " + f, file=sys.stderr)
    print("make_meshes: %d files, %s" % (len(MESHES), "%d problems" % len(failures) if failures else "all checks pass"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
