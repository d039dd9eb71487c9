#!/usr/bin/env python3
"""Writes the small seed corpus of every harness into fuzz/corpus/<harness>/.

Each seed is a valid file of its format (a few points or triangles), so the
fuzzer starts from inputs that reach deep into the readers. Run from the
repository root; the output is committed, rerun only to change the seeds.
"""
import os
import shutil
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "fuzz", "corpus")

CUBE_V = [(v & 1, (v >> 1) & 1, (v >> 2) & 1) for v in range(8)]
CUBE_F = [(0, 2, 1), (1, 2, 3), (4, 5, 6), (5, 7, 6), (0, 1, 4), (1, 5, 4),
          (2, 6, 3), (3, 6, 7), (0, 4, 2), (2, 4, 6), (1, 3, 5), (3, 7, 5)]


def write(harness, name, data):
    os.makedirs(os.path.join(OUT, harness), exist_ok=True)
    with open(os.path.join(OUT, harness, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def ply_binary(big):
    e = ">" if big else "<"
    head = ("ply\nformat %s 1.0\ncomment seed\nelement vertex 8\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
            "element face 12\nproperty list uchar int vertex_indices\nend_header\n"
            % ("binary_big_endian" if big else "binary_little_endian")).encode()
    body = b"".join(struct.pack(e + "fffBBB", *v, 200, 100, 50) for v in CUBE_V)
    body += b"".join(struct.pack(e + "Biii", 3, *f) for f in CUBE_F)
    return head + body


def lzf_literals(data):
    out = b""
    for i in range(0, len(data), 32):
        chunk = data[i:i + 32]
        out += bytes([len(chunk) - 1]) + chunk
    return out


def main():
    shutil.rmtree(OUT, ignore_errors=True)
    # PLY
    write("ply", "cube_le.ply", ply_binary(False))
    write("ply", "cube_be.ply", ply_binary(True))
    write("ply", "cube_ascii.ply",
          "ply\nformat ascii 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double z\n"
          "property float nx\nproperty float ny\nproperty float nz\nelement face 6\n"
          "property list uchar uint vertex_indices\nend_header\n"
          + "".join("%d %d %d 0 0 1\n" % v for v in CUBE_V)
          + "4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n")
    write("ply", "strips.ply",
          "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
          "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
          "0 0 0\n1 0 0\n2 0 0\n0 1 0\n1 1 0\n2 1 0\n11 0 3 1 4 2 5 -1 0 3 1 4\n")
    # STL
    facets = "".join("facet normal 0 0 0\nouter loop\n" + "".join("vertex %d %d %d\n" % CUBE_V[i] for i in f)
                     + "endloop\nendfacet\n" for f in CUBE_F[:4])
    write("stl", "ascii.stl", "solid cube\n" + facets + "endsolid cube\n")
    binary = b"seed".ljust(80, b" ") + struct.pack("<I", len(CUBE_F))
    for f in CUBE_F:
        binary += struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *CUBE_V[i]) for i in f) + b"\0\0"
    write("stl", "binary.stl", binary)
    # OBJ
    write("obj", "cube.obj", "# cube\no cube\n" + "".join("v %d %d %d\n" % v for v in CUBE_V)
          + "vn 0 0 1\nvt 0 0\n" + "".join("f %d/1/1 %d/1/1 %d/1/1\n" % tuple(i + 1 for i in f) for f in CUBE_F[:6])
          + "f -1 -2 -3\nf 1 2 3 4\n")
    # PCD
    fields = "FIELDS x y z normal_x normal_y normal_z intensity\nSIZE 4 4 4 4 4 4 4\nTYPE F F F F F F F\nCOUNT 1 1 1 1 1 1 1\n"
    points = [(i * 0.5, -i * 1.0, 10.0 + i, 0.0, 0.6, 0.8, float(i)) for i in range(6)]
    def pcd(data):
        return ("# .PCD v0.7\nVERSION 0.7\n" + fields + "WIDTH 6\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA %s\n" % data)
    write("pcd", "ascii.pcd", pcd("ascii") + "".join(" ".join("%g" % x for x in p) + "\n" for p in points))
    write("pcd", "binary.pcd", pcd("binary").encode() + b"".join(struct.pack("<7f", *p) for p in points))
    columns = b"".join(struct.pack("<6f", *[p[k] for p in points]) for k in range(7))
    packed = lzf_literals(columns)
    write("pcd", "compressed.pcd", pcd("binary_compressed").encode() + struct.pack("<II", len(packed), len(columns)) + packed)
    # XYZ
    write("xyz", "points.xyz", "# x y z nx ny nz intensity\n" + "".join(" ".join("%g" % x for x in p) + "\n" for p in points))
    write("xyz", "points.csv", "x,y,z\n1,2,3\n4;5;6\n7\t8\t9\n")
    # Markers
    write("markers", "markers.csv", "id,x,y,z\n# comment\nA,0,0,0\nB,0.1,0,0\nC 0 0.1 0\nD;0.1;0.1;0.05\n")
    # COLMAP, parts split at "\n####\n"
    sep = b"\n####\n"
    write("colmap_text", "model.txt",
          b"# cameras\n1 SIMPLE_RADIAL 640 480 500 320 240 0.01\n2 PINHOLE 640 480 500 500 320 240\n" + sep
          + b"# images\n1 1 0 0 0 0 0 2 1 a.jpg\n100 200 -1 110 210 3\n2 0.9 0.1 0 0 0.5 0 2 2 b.jpg\n\n" + sep
          + b"# points\n3 1 2 3 255 0 0 0.25 1 1\n4 -1 -2 -3 0 0 0 0.5\n")
    cams = struct.pack("<Q", 1) + struct.pack("<iiQQ4d", 1, 2, 640, 480, 500, 320, 240, 0.01)
    imgs = struct.pack("<Q", 1) + struct.pack("<i7di", 7, 1, 0, 0, 0, 0.5, 0, 2, 1) + b"img.jpg\0" \
        + struct.pack("<Q", 1) + struct.pack("<ddq", 100.5, 200, -1)
    pts = struct.pack("<Q", 2) + struct.pack("<Q3d3BdQ", 3, 1, 2, 3, 1, 2, 3, 0.25, 1) + struct.pack("<ii", 7, 0) \
        + struct.pack("<Q3d3BdQ", 4, -1, -2, -3, 0, 0, 0, 0.5, 0)
    write("colmap_binary", "model.bin", cams + sep + imgs + sep + pts)
    # JSON inputs: the examples of the repository.
    for example in ("dome", "glass-spheres", "occluded", "sphere-mirror"):
        with open(os.path.join(ROOT, "examples", example, "installation.json"), "rb") as f:
            write("installation", example + ".json", f.read())
    for name in ("press.json", "press_4-20mA.json"):
        with open(os.path.join(ROOT, "examples", "press", name), "rb") as f:
            write("press_config", name, f.read())
    for name in ("304.json", "316.json"):
        with open(os.path.join(ROOT, "examples", "press", name), "rb") as f:
            write("material", name, f.read())


def regressions():
    """The malformed PLY files that crashed fab and sculpt when PLY went to
    assimp unchecked (issue 14); kept in fuzz/regressions/ply/ for replay.
    Crash inputs the fuzzer finds are added beside them by hand."""
    out = os.path.join(ROOT, "fuzz", "regressions", "ply")
    os.makedirs(out, exist_ok=True)
    good = ply_binary(False)
    body = good.index(b"end_header\n") + 11
    cases = {
        "header_no_body.ply": good[:body],
        "truncated_body.ply": good[:body + 70],
        "list_count_255.ply": good[:body + 8 * 15] + b"\xff" + good[body + 8 * 15 + 1:],
    }
    for i in range(body, len(good), 37):
        flipped = bytearray(good)
        flipped[i] ^= 0xFF
        cases["flipped_%04d.ply" % i] = bytes(flipped)
    for name, data in cases.items():
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
    regressions()
