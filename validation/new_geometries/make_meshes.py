#!/usr/bin/python3
"""ASCII STL meshes (metres) of the two plain decks of this folder.

    python3 make_meshes.py hopper --slot 0.021 --angle 30 --height 0.22 --thickness 0.024 --outdir DIR
    python3 make_meshes.py silo --lx 0.06 --ly 0.048 --orifice 0.021 --offset 0.0165 --outdir DIR

hopper: DIR/hopper_walls.stl, the two inclined walls of a wedge hopper whose slot (width --slot,
  centred on x = 0) runs along y over the whole --thickness, walls at --angle degrees from the
  vertical, from z = 0 to --height; DIR/hopper_outlet_plane.stl, a horizontal plane one slot width
  below the slot where the discharge is counted.
silo: DIR/NAME_bottom.stl (NAME from --name, default silo), the floor z = 0 of a box silo (x in +-lx/2, y in +-ly/2) with a square
  orifice of side --orifice centred at (--offset, 0); DIR/NAME_outlet_plane.stl, a horizontal plane
  one orifice side below the floor.
Normals point into the granular material (up for floors, -z for the counting planes, which is
the side fix massflow/mesh's vec_side 0 0 -1 names). Standard library only.
"""

import argparse
import math
import os
import sys


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    length = math.sqrt(sum(x * x for x in n))
    return [x / length for x in n]


def quad(p0, p1, p2, p3, want):
    """Two triangles of the planar quad p0-p1-p2-p3, wound so that their normal is along `want`."""
    tris = [(p0, p1, p2), (p0, p2, p3)]
    if sum(normal(*tris[0])[i] * want[i] for i in range(3)) < 0:
        tris = [(p0, p2, p1), (p0, p3, p2)]
    return tris


def write_stl(path, name, tris):
    with open(path, "w") as out:
        out.write(f"solid {name}\n")
        for a, b, c in tris:
            n = normal(a, b, c)
            out.write(f"  facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}\n    outer loop\n")
            for p in (a, b, c):
                out.write(f"      vertex {p[0]:.9e} {p[1]:.9e} {p[2]:.9e}\n")
            out.write("    endloop\n  endfacet\n")
        out.write(f"endsolid {name}\n")


def horizontal_rect(x0, x1, y0, y1, z, want):
    return quad((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z), want)


def hopper(args):
    half = 0.5 * args.slot
    spread = args.height * math.tan(math.radians(args.angle))
    y0, y1 = 0.0, args.thickness
    tris = []
    # left wall from (-half, 0) up to (-half - spread, height); its normal points to +x and up
    tris += quad((-half, y0, 0.0), (-half, y1, 0.0), (-half - spread, y1, args.height),
                 (-half - spread, y0, args.height), (1.0, 0.0, 0.0))
    tris += quad((half, y0, 0.0), (half, y1, 0.0), (half + spread, y1, args.height),
                 (half + spread, y0, args.height), (-1.0, 0.0, 0.0))
    write_stl(os.path.join(args.outdir, "hopper_walls.stl"), "hopper_walls", tris)
    size = 2.0 * args.slot
    plane = horizontal_rect(-size, size, y0, y1, -args.slot, (0.0, 0.0, -1.0))
    write_stl(os.path.join(args.outdir, "hopper_outlet_plane.stl"), "hopper_outlet_plane", plane)


def silo(args):
    hx, hy, ho = 0.5 * args.lx, 0.5 * args.ly, 0.5 * args.orifice
    xo0, xo1 = args.offset - ho, args.offset + ho
    if xo0 <= -hx or xo1 >= hx or ho >= hy:
        sys.exit(f"make_meshes.py: --orifice {args.orifice} at --offset {args.offset} does not fit the floor")
    up = (0.0, 0.0, 1.0)
    tris = []
    tris += horizontal_rect(-hx, xo0, -hy, hy, 0.0, up)        # left of the orifice
    tris += horizontal_rect(xo1, hx, -hy, hy, 0.0, up)         # right of it
    tris += horizontal_rect(xo0, xo1, -hy, -ho, 0.0, up)       # in front of it
    tris += horizontal_rect(xo0, xo1, ho, hy, 0.0, up)         # behind it
    write_stl(os.path.join(args.outdir, f"{args.name}_bottom.stl"), f"{args.name}_bottom", tris)
    plane = horizontal_rect(-hx, hx, -hy, hy, -args.orifice, (0.0, 0.0, -1.0))
    write_stl(os.path.join(args.outdir, f"{args.name}_outlet_plane.stl"), f"{args.name}_outlet_plane", plane)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="geometry", required=True)
    h = sub.add_parser("hopper")
    h.add_argument("--slot", type=float, required=True)
    h.add_argument("--angle", type=float, required=True, help="wall angle from the vertical [deg]")
    h.add_argument("--height", type=float, required=True)
    h.add_argument("--thickness", type=float, required=True, help="periodic slab thickness (y)")
    s = sub.add_parser("silo")
    s.add_argument("--lx", type=float, required=True)
    s.add_argument("--ly", type=float, required=True)
    s.add_argument("--orifice", type=float, required=True, help="side of the square orifice")
    s.add_argument("--offset", type=float, required=True, help="x of the orifice's centre")
    s.add_argument("--name", default="silo", help="file names NAME_bottom.stl, NAME_outlet_plane.stl")
    for p in (h, s):
        p.add_argument("--outdir", default=".")
    args = parser.parse_args()
    os.makedirs(args.outdir, exist_ok=True)
    hopper(args) if args.geometry == "hopper" else silo(args)


if __name__ == "__main__":
    main()
