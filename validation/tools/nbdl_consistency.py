#!/usr/bin/env python3
"""Are the NBDL head and T1 displacement channels consistent with a neck of constant length?

usage: nbdl_consistency.py [--model CHANNELS.csv] [--step MS] [--fit]

For each volunteer run (and the mean) of validation/data/nbdl_15g_frontal/, the distance from
T1 to the head CG over time, |r0 + (dx_head, dz_head - dz_T1)| - |r0|, with d the channels'
displacements (x forward, z up; the head x channel is already relative to T1, the z channels
relative to the sled: nbdl_head_reference.py) and r0 the head CG's initial position relative to
T1.
A neck of rigid vertebrae changes that distance by its joints' translations (the model's
cervical laws allow about 3 mm of shear or distraction per joint before their stops, 8 joints),
by the curl of the chain (a flexed neck's chord is shorter than its arc) and by the head's
rotation about its condyles (the CG sits some 30 mm from them); a model run has all three. r0 is
taken from a model run's first row (--model: head.cg.pos and t1.pos of a channels.csv, J211 z
down), else the 50M's (45 mm forward, 147 mm up). With --model the same distance is printed for
the model. A volunteer distance that changes by far more than the model's says that the head
and T1 channels need a neck that shortens and lengthens by centimetres: a frame, point or time
base differs between them, or the T1 bracket moved on the back (issue 22's note). --fit: the r0
(forward -40 to 120 mm, up 60 to 260 mm) that makes each run's largest change smallest.

Python 3, no packages.
"""
import csv
import math
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DATA = os.path.join(ROOT, "validation", "data", "nbdl_15g_frontal", "nbdl_15g_frontal_")


def load(channel):
    with open(DATA + channel + ".csv") as f:
        rows = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(rows))


def main(argv):
    model, step, fit = None, 20.0, False
    i = 1
    while i < len(argv):
        if argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        if argv[i] == "--fit":
            fit = True
            i += 1
        elif argv[i] == "--model" and i + 1 < len(argv):
            model = argv[i + 1]
            i += 2
        elif argv[i] == "--step" and i + 1 < len(argv):
            step = float(argv[i + 1])
            i += 2
        else:
            print(f"nbdl_consistency.py: unknown argument '{argv[i]}' (see --help)",
                  file=sys.stderr)
            return 2
    a, h = 0.045, 0.147
    mrows = None
    if model:
        with open(model) as f:
            mrows = list(csv.DictReader(f))
        r = mrows[0]
        a = float(r["head.cg.pos.x"]) - float(r["t1.pos.x"])
        h = -(float(r["head.cg.pos.z"]) - float(r["t1.pos.z"]))
    hx, hz, tx, tz = (load(c) for c in ("head_x_disp", "head_z_disp", "t1_x_disp", "t1_z_disp"))
    runs = [k for k in hx[0] if k.startswith("pid_")] + ["mean"]
    L0 = math.hypot(a, h)
    print(f"change of the head CG - T1 distance (mm); r0 = ({1e3 * a:.0f} mm forward, "
          f"{1e3 * h:.0f} mm up), |r0| = {1e3 * L0:.0f} mm")
    head = "   t " + " ".join(f"{c:>9}" for c in runs) + ("     model" if mrows else "")
    print(head)
    lo = {c: 0.0 for c in runs}
    hi = {c: 0.0 for c in runs}
    mlo = mhi = 0.0
    for k in range(len(hx)):
        t = float(hx[k]["time_ms"])
        vals = []
        for c in runs:
            rx = a + float(hx[k][c]) / 1e3  # relative to T1
            rz = h + (float(hz[k][c]) - float(tz[k][c])) / 1e3
            dl = 1e3 * (math.hypot(rx, rz) - L0)
            lo[c], hi[c] = min(lo[c], dl), max(hi[c], dl)
            vals.append(dl)
        mv = None
        if mrows:
            j = min(range(len(mrows)), key=lambda n: abs(1e3 * float(mrows[n]["time"]) - t))
            r = mrows[j]
            rx = float(r["head.cg.pos.x"]) - float(r["t1.pos.x"])
            rz = -(float(r["head.cg.pos.z"]) - float(r["t1.pos.z"]))
            mv = 1e3 * (math.hypot(rx, rz) - L0)
            mlo, mhi = min(mlo, mv), max(mhi, mv)
        if abs(t / step - round(t / step)) < 1e-9:
            line = f"{t:4.0f} " + " ".join(f"{v:9.0f}" for v in vals)
            print(line + (f" {mv:9.0f}" if mv is not None else ""))
    print("range (mm): " + ", ".join(f"{c} {lo[c]:.0f} to {hi[c]:.0f}" for c in runs) +
          (f"; model {mlo:.0f} to {mhi:.0f}" if mrows else ""))
    if fit:
        for c in runs:
            best = None
            for ai in range(-40, 121, 5):
                for hi_ in range(60, 261, 5):
                    fa, fh = ai / 1e3, hi_ / 1e3
                    l0 = math.hypot(fa, fh)
                    worst = 0.0
                    for k in range(len(hx)):
                        rx = fa + float(hx[k][c]) / 1e3
                        rz = fh + (float(hz[k][c]) - float(tz[k][c])) / 1e3
                        worst = max(worst, abs(math.hypot(rx, rz) - l0))
                    if best is None or worst < best[0]:
                        best = (worst, ai, hi_)
            print(f"fit {c}: r0 ({best[1]}, {best[2]}) mm, largest change {1e3 * best[0]:.0f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
