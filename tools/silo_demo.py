#!/usr/bin/python3
"""The README's main job: the silo of input_scripts/silo/ discharged on 2 MPI ranks, as plain DEM and
as a hybrid DEM-MPM run.

Plain DEM runs on Debian's stock `liggghts` (the reference every hybrid result is judged against); the
hybrid runs the same deck with -var hybrid 1 -var adaptive 1 on liggghts-hybrid (zones from the
distance oracle, the orifice pinned discrete: input_scripts/silo/silo_hybrid.in; --zones pinned for the
hand-drawn layout). Prints both steady discharge rates, the Beverloo estimate and both wall times; writes
results/silo_summary.json and results/silo_mass.png.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "python"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from liggghts_hybrid.silo_jobs import BEVERLOO_C, BEVERLOO_K, read_massflow, run_silo  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--np", type=int, default=2, help="MPI ranks (default 2)")
    ap.add_argument("--results", type=Path, default=REPO / "results", help="output directory")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                    help="override a deck variable (e.g. --var D0 0.018); repeatable")
    ap.add_argument("--dem-only", action="store_true", help="skip the hybrid run")
    ap.add_argument("--zones", choices=["adaptive", "pinned"], default="adaptive", help="hybrid zones (default adaptive)")
    args = ap.parse_args()

    out = args.results
    out.mkdir(parents=True, exist_ok=True)
    variables = dict(args.var)
    print(f"silo demo: plain DEM on stock liggghts, np {args.np} (runs in {out / 'dem'}) ...", flush=True)
    dem, _ = run_silo("dem", out / "dem", exe="liggghts", np_=args.np, variables=variables)

    print(f"  grains filled          {dem.natoms}")
    print(f"  orifice D0             {dem.D0 * 1e3:.1f} mm = {dem.D0 / dem.dmean:.1f} d (d = {dem.dmean * 1e3:.1f} mm)")
    print(f"  bulk density rho_b     {dem.rho_b:.0f} kg/m^3 (settled bed, core region)")
    print(f"  DEM discharge rate     {dem.rate_kg_s:.4f} +- {dem.rate_err_kg_s:.4f} kg/s "
          f"(fit over 20-80 % of the discharged mass, t = {dem.window_s[0]:.2f}-{dem.window_s[1]:.2f} s)")
    print(f"  Beverloo estimate      {dem.beverloo_kg_s:.4f} kg/s (C = {BEVERLOO_C}, k = {BEVERLOO_K}); "
          f"DEM/Beverloo = {dem.rate_kg_s / dem.beverloo_kg_s:.3f}")
    print(f"  DEM wall time          {dem.wall_s:.1f} s total, {dem.wall_discharge_s:.1f} s of it discharging")

    hyb = None
    if not args.dem_only:
        exe = "liggghts-hybrid"
        print(f"silo demo: hybrid DEM-MPM on liggghts-hybrid, np {args.np} (runs in {out / 'hybrid'}) ...",
              flush=True)
        hyb, _ = run_silo("hybrid", out / "hybrid", exe=exe, np_=args.np,
                          variables={**variables, "hybrid": 1, "adaptive": int(args.zones == "adaptive")})
        err = hyb.rate_kg_s / dem.rate_kg_s - 1.0
        print(f"  hybrid discharge rate  {hyb.rate_kg_s:.4f} +- {hyb.rate_err_kg_s:.4f} kg/s "
              f"(t = {hyb.window_s[0]:.2f}-{hyb.window_s[1]:.2f} s); hybrid/DEM - 1 = {100 * err:+.1f} %")
        print(f"  hybrid wall time       {hyb.wall_s:.1f} s total, {hyb.wall_discharge_s:.1f} s of it discharging; "
              f"speed-up (DEM/hybrid discharge wall time) = {dem.wall_discharge_s / hyb.wall_discharge_s:.2f}")
        print(f"  hybrid mass balance    filled - left - discharged = {hyb.mass_lost_kg:.2e} kg")

    summary = {
        "dem_rate_kg_s": dem.rate_kg_s,
        "dem_rate_err_kg_s": dem.rate_err_kg_s,
        "dem_wall_s": dem.wall_s,
        "dem_wall_discharge_s": dem.wall_discharge_s,
        "hybrid_rate_kg_s": hyb.rate_kg_s if hyb else None,
        "hybrid_rate_err_kg_s": hyb.rate_err_kg_s if hyb else None,
        "hybrid_wall_s": hyb.wall_s if hyb else None,
        "hybrid_wall_discharge_s": hyb.wall_discharge_s if hyb else None,
        "hybrid_zones": args.zones if hyb else None,
        "speedup": dem.wall_discharge_s / hyb.wall_discharge_s if hyb else None,
        "beverloo_rate_kg_s": dem.beverloo_kg_s,
        "beverloo": {"C": BEVERLOO_C, "k": BEVERLOO_K, "rho_b_kg_m3": dem.rho_b},
        "natoms": dem.natoms,
        "D0_m": dem.D0,
        "d_m": dem.dmean,
        "np": args.np,
        "dem": dem.as_dict(),
        "hybrid": hyb.as_dict() if hyb else None,
    }
    (out / "silo_summary.json").write_text(json.dumps(summary, indent=2) + "\n")

    t, m = read_massflow(out / "dem" / "massflow.txt")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, m, label=f"DEM (stock liggghts, np {args.np})")
    if hyb:
        th, mh = read_massflow(out / "hybrid" / "massflow.txt")
        ax.plot(th, mh, label=f"hybrid (liggghts-hybrid, np {args.np})")
    t0, t1 = dem.window_s
    m_mid = m[(t >= t0) & (t <= t1)]
    ax.plot([t0, t1], [m_mid[0], m_mid[0] + dem.rate_kg_s * (t1 - t0)], "k--",
            label=f"fit {dem.rate_kg_s:.3f} kg/s")
    ax.plot([t0, t1], [m_mid[0], m_mid[0] + dem.beverloo_kg_s * (t1 - t0)], ":",
            label=f"Beverloo {dem.beverloo_kg_s:.3f} kg/s")
    ax.set_xlabel("time since opening [s]")
    ax.set_ylabel("discharged mass [kg]")
    ax.set_title(f"Silo discharge, D0 = {dem.D0 / dem.dmean:.1f} d, {dem.natoms} grains")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "silo_mass.png", dpi=120)
    print(f"wrote {out / 'silo_summary.json'} and {out / 'silo_mass.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
