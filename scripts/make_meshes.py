#!/usr/bin/env python3
"""Writes the two mesh objects of docs/objects.md ("Meshes for the experiments") as Wavefront OBJ
files in metres, closed and consistently wound (outward normals, counter-clockwise seen from
outside):

  banana.obj       a curved tube: a 110 degree section of a torus (centre-line radius 5 cm, tube
                   radius 1.2 cm) with flat end caps, lying flat on the table; its centre of mass
                   lies 6.7 mm inside the tube's centre line, in the material.
  tapered_bar.obj  a bar 12 cm long, 2.5 cm tall, 5 cm wide at one end and 2 cm at the other (a
                   prism over a trapezoid): its centre of mass lies towards the wide end, 8.6 mm
                   from the middle of its length.

  make_meshes.py [OUT_DIR]   (default assets/meshes)
"""
import math
import os
import sys


def write_obj(path, vertices, faces, comment):
    lines = [f"# {comment}", "# written by scripts/make_meshes.py; units: metres"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


def banana(major=0.05, minor=0.012, sweep_deg=110.0, rings=33, sides=20):
    v, f = [], []
    a0 = -math.radians(sweep_deg) / 2
    for i in range(rings):
        a = a0 + math.radians(sweep_deg) * i / (rings - 1)
        for j in range(sides):
            b = 2 * math.pi * j / sides
            r = major + minor * math.cos(b)
            v.append((r * math.cos(a), r * math.sin(a), minor * math.sin(b)))
    for i in range(rings - 1):
        for j in range(sides):
            p, q = i * sides + j, i * sides + (j + 1) % sides
            # Ring i to ring i + 1 runs counter-clockwise around z; b runs from the outside up.
            f.append((p, p + sides, q + sides))
            f.append((p, q + sides, q))
    for end, ring in (("start", 0), ("end", rings - 1)):
        a = a0 + (math.radians(sweep_deg) if ring else 0)
        centre = len(v)
        v.append((major * math.cos(a), major * math.sin(a), 0.0))
        for j in range(sides):
            p, q = ring * sides + j, ring * sides + (j + 1) % sides
            f.append((centre, p, q) if end == "start" else (centre, q, p))
    return v, f


def tapered_bar(length=0.12, wide=0.05, narrow=0.02, height=0.025):
    hl = length / 2
    base = [(-hl, -wide / 2), (hl, -narrow / 2), (hl, narrow / 2), (-hl, wide / 2)]
    v = [(x, y, 0.0) for x, y in base] + [(x, y, height) for x, y in base]
    f = [(0, 3, 2), (0, 2, 1), (4, 5, 6), (4, 6, 7)]  # bottom (facing -z), top (+z)
    for k in range(4):
        n = (k + 1) % 4
        f += [(k, n, n + 4), (k, n + 4, k + 4)]
    return v, f


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "assets/meshes"
    os.makedirs(out, exist_ok=True)
    write_obj(os.path.join(out, "banana.obj"), *banana(), "banana: a 110 degree torus section")
    write_obj(os.path.join(out, "tapered_bar.obj"), *tapered_bar(),
              "tapered_bar: 12 cm long, 5 to 2 cm wide, 2.5 cm tall")


if __name__ == "__main__":
    main()
