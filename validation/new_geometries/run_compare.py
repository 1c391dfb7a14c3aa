#!/usr/bin/python3
"""Plain DEM against its hybridized deck on two geometries not in input_scripts/ (issue 29).

For each geometry (hopper.in, silo.in, cylinder.in beside this script) and each insertion seed:
  1. the plain deck runs on stock liggghts;
  2. tools/hybridize turns it into a hybrid deck (no edits afterwards; the coupler is defined before
     the run that holds the settled bed with the outlet closed, so that the bed is converted at rest);
  3. the hybrid deck runs on liggghts-hybrid with the same -var values;
  4. from each massflow.txt the steady rate is the least-squares slope of the discharged mass over
     the times in which the DEM run of that seed discharged 20 % to 80 % of the mass it discharged in
     tdischarge (the same window for its hybrid run; the hybrid's own 20-80 % rate is kept too).
The coupler's first conversion line gives the material points it made; the first dump frame after
it gives the hybrid grains (twin types) and points then, and the frame nearest the opening the
points left when the outlet opens.

    validation/new_geometries/run_compare.py [--geometries hopper silo cylinder] [--seeds 32452843 15485863]
        [--workdir results/new_geometries] [--material FILE] [--reuse] [--var NAME VALUE]...
        [--pin REGION=LABEL --tag _TAG]

Writes validation/new_geometries/compare{TAG}.json (or --json) and prints the table.
Stdlib and numpy only.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
STOCK = os.environ.get("LH_STOCK_LIGGGHTS", "/usr/bin/liggghts")
HYBRID = os.environ.get("LH_HYBRID_LIGGGHTS", str(REPO / "build" / "bin" / "liggghts-hybrid"))
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", "1"]

# mesh generator arguments and the run before which hybridize defines the coupler (the hold run)
GEOMETRIES = {
    "hopper": {"mesh": ["hopper", "--slot", "0.021", "--angle", "30", "--height", "0.25", "--thickness", "0.024"],
               "at_run": 3},
    "silo": {"mesh": ["silo", "--lx", "0.072", "--ly", "0.054", "--orifice", "0.021", "--offset", "0.015"],
             "at_run": 2},
    "cylinder": {"mesh": ["silo", "--lx", "0.1", "--ly", "0.1", "--orifice", "0.021", "--offset", "0",
                          "--name", "cylinder"], "at_run": 2},
}
CONVERSION = re.compile(r"hybrid/coupling: step (\d+): (\d+) grains homogenized into (\d+) new material points; "
                        r"(\d+) points enriched into (\d+) new grains")
WINDOW = (0.2, 0.8)


def run(cmd, cwd, log_name):
    """Run cmd in cwd, stdout and stderr to log_name; return the wall time. A failed run stops the script."""
    t0 = time.perf_counter()
    with open(cwd / log_name, "w") as out:
        rc = subprocess.run(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL).returncode
    wall = time.perf_counter() - t0
    if rc != 0:
        tail = (cwd / log_name).read_text(errors="replace").splitlines()[-15:]
        sys.exit(f"run_compare.py: {' '.join(map(str, cmd))} failed in {cwd} (exit {rc}):\n" + "\n".join(tail))
    return wall


def steady_rate(massflow: Path, t_window=None):
    """Slope [kg/s] of discharged mass against time: between WINDOW fractions of the run's own final
    mass, or over the times t_window (the DEM run's window, for its hybrid run)."""
    data = np.loadtxt(massflow, comments="#", ndmin=2)
    t, m = data[:, 0], data[:, 1]
    final = m[-1]
    if t_window is None:
        sel = (m >= WINDOW[0] * final) & (m <= WINDOW[1] * final) if final > 0 else np.zeros(len(t), bool)
    else:
        sel = (t >= t_window[0]) & (t <= t_window[1])
    if sel.sum() < 3:
        return {"rate": float("nan"), "final_mass": float(final), "t_window": None, "samples": int(sel.sum())}
    slope, _ = np.polyfit(t[sel], m[sel], 1)
    return {"rate": float(slope), "final_mass": float(final), "t_window": [float(t[sel][0]), float(t[sel][-1])],
            "t_end": float(t[-1]), "samples": int(sel.sum())}


def count_types(dump: Path):
    """{type: count} of one LIGGGHTS dump custom frame (columns id type ...)."""
    lines = dump.read_text().splitlines()
    start = next(i for i, s in enumerate(lines) if s.startswith("ITEM: ATOMS")) + 1
    counts = {}
    for s in lines[start:]:
        t = int(s.split()[1])
        counts[t] = counts.get(t, 0) + 1
    return counts


def frames(rundir: Path, geometry: str):
    return sorted((int(p.stem.split("_")[-1]), p) for p in rundir.glob(f"{geometry}_*.dump"))


def hybrid_census(rundir: Path, geometry: str, ntypes: int, open_step: int):
    """Points and hybrid grains from the coupler's first conversion line and the dump frames."""
    log = (rundir / "screen.txt").read_text(errors="replace")
    conv = [tuple(map(int, m.groups())) for m in CONVERSION.finditer(log)]
    if not conv:
        sys.exit(f"run_compare.py: no hybrid/coupling conversion line in {rundir}/screen.txt")
    step0, homogenized, points_made = conv[0][0], conv[0][1], conv[0][2]
    base = (ntypes - 1) // 2                           # create_box 2N+1: twins N+1..2N, points 2N+1
    twin_types, point_type = range(base + 1, 2 * base + 1), ntypes
    fr = frames(rundir, geometry)
    after = [(s, p) for s, p in fr if s >= step0]
    at_conv = count_types(after[0][1])
    at_open = count_types(min(fr, key=lambda sp: abs(sp[0] - open_step))[1])
    return {"conversion_step": step0, "grains_homogenized": homogenized, "points_made": points_made,
            "census_step": after[0][0],
            "points_at_conversion": at_conv.get(point_type, 0),
            "hybrid_grains_at_conversion": sum(at_conv.get(t, 0) for t in twin_types),
            "points_at_opening": at_open.get(point_type, 0),
            "hybrid_grains_at_opening": sum(at_open.get(t, 0) for t in twin_types),
            "conversions": len(conv)}


def open_step_of(rundir: Path):
    """Step at which the outlet opened: the first step of the last run (from 'Step' headers)."""
    log = (rundir / "screen.txt").read_text(errors="replace")
    starts = re.findall(r"^\s*Step\s+Time.*\n\s*(\d+)", log, flags=re.M)
    return int(starts[-1])


def run_arm(geometry, arm, deck, seed, workdir, meshdir, reuse, deck_vars, tag):
    rundir = workdir / (f"{geometry}_s{seed}_{arm}" + (tag if arm == "hybrid" else ""))
    result_file = rundir / "result.json"
    if reuse and result_file.exists():
        return {"rundir": rundir.name, **json.loads(result_file.read_text())}
    rundir.mkdir(parents=True, exist_ok=True)
    for old in rundir.glob("*.dump"):
        old.unlink()
    exe = STOCK if arm == "dem" else HYBRID
    cmd = MPIRUN + [exe, "-in", str(deck), "-log", "log.liggghts", "-var", "seed", str(seed),
                    "-var", "meshdir", str(meshdir), "-var", "outdir", "."]
    for name, value in deck_vars:
        cmd += ["-var", name, value]
    wall = run(cmd, rundir, "screen.txt")
    result = {"geometry": geometry, "arm": arm, "seed": seed, "rundir": rundir.name, "wall_s": wall, **steady_rate(rundir / "massflow.txt")}
    inserted = re.search(r"a total of (\d+) particle templates", (rundir / "screen.txt").read_text(errors="replace"))
    result["grains_inserted"] = int(inserted.group(1)) if inserted else None
    if arm == "hybrid":
        ntypes = int(re.search(r"^create_box\s+(\d+)", deck.read_text(), flags=re.M).group(1))
        result.update(hybrid_census(rundir, geometry, ntypes, open_step_of(rundir)))
    result_file.write_text(json.dumps(result, indent=1))
    return result


def hybridize(geometry, workdir, material, pins, tag):
    plain = HERE / f"{geometry}.in"
    out = workdir / f"{geometry}_hybrid{tag}.in"
    cmd = [str(REPO / "tools" / "hybridize"), str(plain), "-o", str(out),
           "--at-run", str(GEOMETRIES[geometry]["at_run"])]
    if material:
        cmd += ["--material", str(Path(material).resolve())]
    for pin in pins:
        cmd += ["--pin", pin]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"run_compare.py: {' '.join(cmd)} failed (exit {proc.returncode}): {proc.stderr.strip()}")
    return out, proc.stderr.strip()


def table(rows):
    head = (f"{'geometry':8} {'seed':>9} {'DEM kg/s':>9} {'hyb kg/s':>9} {'diff %':>7} {'points':>7} "
            f"{'hyb gr.':>7} {'pts@open':>8} {'DEM s':>6} {'hyb s':>6}")
    lines = [head]
    for r in rows:
        lines.append(f"{r['geometry']:8} {r['seed']:>9} {r['dem_rate']:9.4f} {r['hybrid_rate']:9.4f} "
                     f"{r['diff_percent']:+7.2f} {r['points_at_conversion']:>7} {r['hybrid_grains_at_conversion']:>7} "
                     f"{r['points_at_opening']:>8} {r['dem_wall_s']:6.0f} {r['hybrid_wall_s']:6.0f}")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--geometries", nargs="+", default=list(GEOMETRIES), choices=list(GEOMETRIES))
    ap.add_argument("--seeds", nargs="+", type=int, default=[32452843, 15485863])
    ap.add_argument("--arms", nargs="+", default=["dem", "hybrid"], choices=["dem", "hybrid"])
    ap.add_argument("--workdir", type=Path, default=REPO / "results" / "new_geometries")
    ap.add_argument("--material", help="a file with one fix mpm/material, passed to hybridize --material")
    ap.add_argument("--reuse", action="store_true", help="keep runs whose result.json exists")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                    help="a -var for both decks (a smoke test: --var tsettle 0.02 ...)")
    ap.add_argument("--pin", action="append", default=[], metavar="REGION=LABEL",
                    help="passed to hybridize --pin (a region both decks define, e.g. outlet=discrete)")
    ap.add_argument("--tag", default="", help="suffix of the hybrid runs' folders and of the JSON (DEM runs are shared)")
    ap.add_argument("--json", type=Path, help="default: compare{TAG}.json beside this script")
    args = ap.parse_args()
    args.workdir = args.workdir.resolve()
    args.json = args.json or HERE / f"compare{args.tag}.json"
    rows, runs = [], []
    for geometry in args.geometries:
        meshdir = args.workdir / "meshes"
        meshdir.mkdir(parents=True, exist_ok=True)
        subprocess.run([sys.executable, str(HERE / "make_meshes.py")] + GEOMETRIES[geometry]["mesh"]
                       + ["--outdir", str(meshdir)], check=True)
        hdeck, note = hybridize(geometry, args.workdir, args.material, args.pin, args.tag)
        for seed in args.seeds:
            res = {arm: run_arm(geometry, arm, HERE / f"{geometry}.in" if arm == "dem" else hdeck, seed,
                                args.workdir, meshdir, args.reuse, args.var, args.tag) for arm in args.arms}
            runs += list(res.values())
            print(json.dumps(res), flush=True)
            if len(res) < 2:
                continue
            dem, hyb = res["dem"], res["hybrid"]
            # both arms over the DEM run's window: a hybrid that nearly stops has no 20-80 % window of its own
            hyb_own = hyb["rate"]
            hyb = {**hyb, **steady_rate(args.workdir / hyb["rundir"] / "massflow.txt", dem["t_window"])}
            rows.append({"geometry": geometry, "seed": seed, "dem_rate": dem["rate"], "hybrid_rate": hyb["rate"],
                         "diff_percent": 100.0 * (hyb["rate"] / dem["rate"] - 1.0), "t_window": dem["t_window"],
                         "hybrid_rate_own_window": hyb_own,
                         "within_5_percent": abs(hyb["rate"] / dem["rate"] - 1.0) <= 0.05,
                         **{k: hyb[k] for k in ("points_made", "points_at_conversion", "hybrid_grains_at_conversion",
                                                "points_at_opening", "hybrid_grains_at_opening", "conversions")},
                         "dem_wall_s": dem["wall_s"], "hybrid_wall_s": hyb["wall_s"],
                         "hybridize_note": note})
    summary = {"deck_vars": dict(args.var), "pins": args.pin,
               "window": f"slope of discharged mass over the times in which the DEM run discharged {WINDOW[0]:.0%}-"
                         f"{WINDOW[1]:.0%} of its mass discharged in tdischarge (both arms)", "material": args.material or "hybridize default",
               "table": rows, "runs": runs}
    args.json.write_text(json.dumps(summary, indent=1) + "\n")
    print(table(rows))


if __name__ == "__main__":
    main()
