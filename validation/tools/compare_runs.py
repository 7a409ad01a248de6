#!/usr/bin/env python3
"""Accuracy of one run against a reference run of the same load case (issue 23).

Rates the 11 NBDL channels of SIM.csv against REF.csv with ISO/TS 18571 (`hbm rate`) and
compares HIC15, Nij and the maximum chest deflection (`hbm criteria`). Both files are
channels.csv files written by `hbm run`, e.g. the default integrator against the reference
(`integrator.method` cvode_bdf, `integrator.rtol` 1e-8).

    validation/tools/compare_runs.py SIM.csv REF.csv [--hbm build/bin/hbm] [--check]

--check exits 1 unless every channel rates R >= 0.95 and every criterion is within 3 %.
"""
import argparse
import json
import subprocess
import sys

CHANNELS = [
    "head.cg.pos.x", "head.cg.pos.z", "head.cg.acc.x", "head.cg.acc.z", "head.angle.y",
    "head.angacc.y", "t1.pos.x", "t1.pos.z", "t1.acc.x", "t1.acc.z", "t1.angle.y",
]
CRITERIA = ["hic15", "nij_max", "chest_deflection_max_m"]
R_MIN, CRITERIA_TOL = 0.95, 0.03


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("sim")
    ap.add_argument("ref")
    ap.add_argument("--hbm", default="build/bin/hbm")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    ok = True
    print(f"{'channel':<16} {'R':>6}")
    for ch in CHANNELS:
        out = subprocess.run([a.hbm, "rate", a.sim, a.ref, "--sim-column", ch, "--ref-column", ch,
                              "--json"], check=True, capture_output=True, text=True).stdout
        r = json.loads(out)["overall"]
        ok = ok and r >= R_MIN
        print(f"{ch:<16} {r:6.3f}{'' if r >= R_MIN else '  below ' + str(R_MIN)}")

    def criteria(path):
        out = subprocess.run([a.hbm, "criteria", path, "--json"], check=True,
                             capture_output=True, text=True).stdout
        return json.loads(out)

    cs, cr = criteria(a.sim), criteria(a.ref)
    print(f"\n{'criterion':<24} {'sim':>10} {'ref':>10} {'diff':>8}")
    for k in CRITERIA:
        s, r = cs[k], cr[k]
        d = (s - r) / r if r != 0 else float("inf")
        ok = ok and abs(d) <= CRITERIA_TOL
        print(f"{k:<24} {s:10.4g} {r:10.4g} {100 * d:7.2f}%")
    if a.check and not ok:
        print(f"\nnot within R >= {R_MIN} and {100 * CRITERIA_TOL:.0f} %")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
