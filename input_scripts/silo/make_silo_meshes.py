#!/usr/bin/env python3
"""Write the ASCII STL meshes of a flat-bottomed cylindrical silo (SI units, metres).

Called by silo.in through LIGGGHTS's `shell` command; can also be run by hand:

    python3 make_silo_meshes.py --diameter 0.09 --wall-height 0.25 \
        --orifice 0.024 --segments 0 --grain-diameter 0.003 --outdir .

Files written to --outdir (created if missing):
  silo_wall.stl            cylinder side, radius D/2, z = 0 .. wall height, normals point inwards
  silo_bottom_closed.stl   full flat disk at z = 0 (annulus + orifice plug), normals +z
  silo_bottom_orifice.stl  flat annulus at z = 0 with a centred hole of the orifice diameter, normals +z
  massflow_plane.stl       square plane of side --plane-size at z = -plane_depth, normals -z
                           (the outlet side, i.e. vec_side 0 0 -1 of fix massflow/mesh)

Geometry conventions
  * The silo axis is the z axis; the bottom is the plane z = 0.
  * All polygon vertices lie ON the circles (inscribed polygons). The largest gap between a
    facet and the true circle (the sagitta) is R*(1 - cos(pi/N)); it is printed.
  * Every ring (cylinder rings, hole circle, outer circle, intermediate radial rings) uses the
    same N angular segments at the same angles, so the meshes share vertices where they meet
    and there are no T-junctions or slivers. Radial rings of the bottom are spaced
    geometrically so that each quad has aspect ratio <= --max-aspect; the cylinder is cut into
    height bands for the same reason. Each quad is split into two triangles.
  * --segments 0 (the default) picks the smallest multiple of 8 for which the sagitta of the
    silo wall is below --facet-tol x --grain-diameter (default 1 % of the grain diameter).

Only the Python standard library is used.
"""

import argparse
import math
import os
import sys


def unit(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class Tri:
    """Triangle with vertices ordered counter-clockwise about the wanted normal."""

    __slots__ = ("v", "n")

    def __init__(self, a, b, c, want):
        n = cross(sub(b, a), sub(c, a))
        if dot(n, want) < 0.0:  # enforce the orientation asked for
            b, c = c, b
            n = (-n[0], -n[1], -n[2])
        self.v = (a, b, c)
        self.n = unit(n)


def write_stl(path, name, tris):
    with open(path, "w") as f:
        f.write("solid %s\n" % name)
        for t in tris:
            f.write("  facet normal %.9e %.9e %.9e\n" % tuple(c + 0.0 for c in t.n))
            f.write("    outer loop\n")
            for p in t.v:
                f.write("      vertex %.12e %.12e %.12e\n" % p)
            f.write("    endloop\n")
            f.write("  endfacet\n")
        f.write("endsolid %s\n" % name)
        f.flush()
        os.fsync(f.fileno())


def min_angle_deg(t):
    a, b, c = t.v
    best = 180.0
    for p, q, r in ((a, b, c), (b, c, a), (c, a, b)):
        u, w = sub(q, p), sub(r, p)
        cosang = dot(u, w) / math.sqrt(dot(u, u) * dot(w, w))
        best = min(best, math.degrees(math.acos(max(-1.0, min(1.0, cosang)))))
    return best


def ring(r, z, n):
    return [(r * math.cos(2.0 * math.pi * i / n), r * math.sin(2.0 * math.pi * i / n), z)
            for i in range(n)]


def quads_between(ring_a, ring_b, want_fn):
    """Triangulate the band between two rings with the same segment count."""
    n = len(ring_a)
    tris = []
    for i in range(n):
        j = (i + 1) % n
        a0, a1, b0, b1 = ring_a[i], ring_a[j], ring_b[i], ring_b[j]
        # alternate the diagonal so the mesh has no preferred handedness
        if i % 2 == 0:
            pairs = ((a0, a1, b1), (a0, b1, b0))
        else:
            pairs = ((a0, a1, b0), (a1, b1, b0))
        for p, q, r in pairs:
            cen = ((p[0] + q[0] + r[0]) / 3.0, (p[1] + q[1] + r[1]) / 3.0, (p[2] + q[2] + r[2]) / 3.0)
            tris.append(Tri(p, q, r, want_fn(cen)))
    return tris


def radial_rings(r_in, r_out, n, max_aspect):
    """Radii from r_in to r_out, geometrically spaced, quads of aspect <= max_aspect."""
    chord_factor = 2.0 * math.sin(math.pi / n)  # chord = r * chord_factor
    growth = 1.0 + max_aspect * chord_factor
    nr = max(1, int(math.ceil(math.log(r_out / r_in) / math.log(growth))))
    return [r_in * (r_out / r_in) ** (k / nr) for k in range(nr + 1)]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--diameter", type=float, default=0.09, help="silo diameter D [m] (0.09)")
    ap.add_argument("--wall-height", type=float, default=0.25, help="height of the silo wall [m] (0.25)")
    ap.add_argument("--orifice", type=float, default=0.024, help="orifice diameter D0 [m] (0.024)")
    ap.add_argument("--segments", type=int, default=0,
                    help="segments around the circumference; 0 = automatic from --facet-tol (0)")
    ap.add_argument("--grain-diameter", type=float, default=0.003,
                    help="mean grain diameter [m], used for the automatic segment count (0.003)")
    ap.add_argument("--facet-tol", type=float, default=0.01,
                    help="max wall sagitta as a fraction of the grain diameter (0.01)")
    ap.add_argument("--max-aspect", type=float, default=4.0,
                    help="max aspect ratio of the quads that are split into triangles (4)")
    ap.add_argument("--plane-depth", type=float, default=None,
                    help="depth of the massflow plane below z=0 [m] (default: 1 orifice diameter)")
    ap.add_argument("--plane-size", type=float, default=None,
                    help="side of the square massflow plane [m] (default: the silo diameter)")
    ap.add_argument("--outdir", default=".", help="output directory (.)")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)

    R, r0, H = 0.5 * a.diameter, 0.5 * a.orifice, a.wall_height
    if not (0.0 < r0 < R):
        ap.error("need 0 < orifice < diameter")
    if H <= 0.0:
        ap.error("wall height must be > 0")

    n = a.segments
    if n <= 0:
        tol = a.facet_tol * a.grain_diameter
        if tol >= R:
            n = 16
        else:
            nmin = math.pi / math.acos(1.0 - tol / R)
            n = max(16, 8 * int(math.ceil(nmin / 8.0)))
    if n < 3:
        ap.error("need at least 3 segments")

    depth = a.plane_depth if a.plane_depth is not None else a.orifice
    size = a.plane_size if a.plane_size is not None else a.diameter
    if size <= a.orifice:
        ap.error("the massflow plane must be larger than the orifice")

    os.makedirs(a.outdir, exist_ok=True)

    # ---- cylinder wall: height bands so that band height <= max_aspect * chord
    chord = 2.0 * R * math.sin(math.pi / n)
    nz = max(1, int(math.ceil(H / (a.max_aspect * chord))))
    rings = [ring(R, H * k / nz, n) for k in range(nz + 1)]
    inward = lambda c: (-c[0], -c[1], 0.0)
    wall = []
    for k in range(nz):
        wall += quads_between(rings[k], rings[k + 1], inward)

    # ---- bottom: annulus from the hole circle to the outer circle
    up = lambda c: (0.0, 0.0, 1.0)
    radii = radial_rings(r0, R, n, a.max_aspect)
    bottom_rings = [ring(r, 0.0, n) for r in radii]
    annulus = []
    for k in range(len(bottom_rings) - 1):
        annulus += quads_between(bottom_rings[k], bottom_rings[k + 1], up)

    # ---- plug of the orifice: fan from the centre to the hole circle (same vertices)
    centre = (0.0, 0.0, 0.0)
    hole = bottom_rings[0]
    plug = [Tri(centre, hole[i], hole[(i + 1) % n], (0.0, 0.0, 1.0)) for i in range(n)]

    # ---- massflow plane
    h, zp = 0.5 * size, -depth
    c = [(-h, -h, zp), (h, -h, zp), (h, h, zp), (-h, h, zp)]
    down = (0.0, 0.0, -1.0)
    plane = [Tri(c[0], c[1], c[2], down), Tri(c[0], c[2], c[3], down)]

    out = {
        "silo_wall.stl": ("silo_wall", wall),
        "silo_bottom_closed.stl": ("silo_bottom_closed", annulus + plug),
        "silo_bottom_orifice.stl": ("silo_bottom_orifice", annulus),
        "massflow_plane.stl": ("massflow_plane", plane),
    }
    for fname, (solid, tris) in out.items():
        write_stl(os.path.join(a.outdir, fname), solid, tris)

    if not a.quiet:
        sag = R * (1.0 - math.cos(math.pi / n))
        print("make_silo_meshes: D=%g H=%g D0=%g N=%d -> %s" % (a.diameter, H, a.orifice, n, a.outdir))
        print("make_silo_meshes: wall sagitta %.3e m = %.2f %% of grain diameter %g m"
              % (sag, 100.0 * sag / a.grain_diameter, a.grain_diameter))
        print("make_silo_meshes: hole polygon area / circle area = %.5f"
              % ((0.5 * n * math.sin(2.0 * math.pi / n)) / math.pi))
        for fname, (solid, tris) in out.items():
            print("make_silo_meshes: %-24s %6d triangles, min angle %.2f deg"
                  % (fname, len(tris), min(min_angle_deg(t) for t in tris)))
        print("make_silo_meshes: massflow plane z = %g, side %g" % (zp, size))
    return 0


if __name__ == "__main__":
    sys.exit(main())
