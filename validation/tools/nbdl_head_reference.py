#!/usr/bin/env python3
"""What are the NBDL head displacement channels relative to: the sled, or T1?

usage: nbdl_head_reference.py [--model CHANNELS.csv] [--check] [--bound OUT.csv --from MS]

1. The head x channel against the data's own accelerations. For each volunteer run (and the
   mean) of validation/data/nbdl_15g_frontal/ this integrates twice, from rest at t = 0:

       X_T1(t)   = integral integral (a_head - a_T1)      the head's x motion relative to T1
       X_sled(t) = integral integral (a_head - a_sled)    the head's x motion relative to the sled

   with a_head the head x acceleration channel (g, sled axes), a_sled the run's own pulse
   (validation/cases/data/, reconstructed from the same run's T1 channels: a_sled = a_T1 - x_T1'',
   so that a_T1 = a_sled + x_T1'' and X_T1 = X_sled - x_T1, x_T1 the T1 x displacement channel),
   and prints the rms and the largest difference of the head x displacement channel from each
   over 0 to 299 ms. A difference of a millimetre or two says which motion the channel is.

2. Which reading of the head z channel a neck of constant length allows. A head and neck turned
   rigidly about T1 by the head's rotation theta (the head rotation channel) moves the head CG by
   R(theta) r0 - r0 relative to T1 (r0 the head CG's initial position relative to T1: from the
   first row of --model, else the 50M's 45 mm forward, 147 mm up). The real neck bends over
   several joints and the head turns on its condyles too, so the rigid turn is approximate (a
   few centimetres); but it tells a reading of a channel that needs the neck to stretch by
   decimetres. For each run this prints the rms, over the rebound (170 to 299 ms, after the
   largest flexion), of the channel's head-T1 motion against the rigid turn: for z read relative
   to T1 (the head z channel as it is) and relative to the sled (head z minus T1 z), and for x
   read relative to T1 (the head x channel).

--model: also r0 from the model. --check: exit status 1 unless the head x channel meets X_T1
within 3 mm rms in every run.

3. --bound OUT.csv --from MS (with --model): the best a neck of constant length can do on the
   head x channel, for `hbm validate --channels-from OUT.csv --case nbdl_15g_frontal`. OUT.csv is
   the model's channels.csv with head.cg.pos.x replaced so that the head CG's x relative to T1
   follows the volunteer mean exactly up to MS and, after it, the rigid turn of part 2 by the
   volunteers' own mean head rotation (continued from its value at MS). Its head x rating is what
   a model that matched the volunteers perfectly until MS and then kept its neck's length while
   following their head rotation would score.

Python 3, no packages.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import nbdl_free_flight as ff  # noqa: E402  (the data tables, interpolation, integration)


def rms_max(a, b, keep):
    e = [a[k] - b[k] for k in keep]
    return (sum(x * x for x in e) / len(e)) ** 0.5, max(abs(x) for x in e)


def main(argv):
    model, check, bound, cut = None, False, None, None
    i = 1
    while i < len(argv):
        if argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        if argv[i] == "--check":
            check = True
            i += 1
        elif argv[i] == "--bound" and i + 1 < len(argv):
            bound = argv[i + 1]
            i += 2
        elif argv[i] == "--from" and i + 1 < len(argv):
            cut = float(argv[i + 1])
            i += 2
        elif argv[i] == "--model" and i + 1 < len(argv):
            model = argv[i + 1]
            i += 2
        else:
            print(f"nbdl_head_reference.py: unknown argument '{argv[i]}' (see --help)",
                  file=sys.stderr)
            return 2
    if bound is not None and (model is None or cut is None):
        print("nbdl_head_reference.py: --bound needs --model and --from (see --help)",
              file=sys.stderr)
        return 2
    ts, hx = ff.table(ff.DATA + "head_x_disp.csv")
    _, hz = ff.table(ff.DATA + "head_z_disp.csv")
    _, hr = ff.table(ff.DATA + "head_y_rotation.csv")
    _, ha = ff.table(ff.DATA + "head_x_accel.csv")
    _, tx = ff.table(ff.DATA + "t1_x_disp.csv")
    _, tz = ff.table(ff.DATA + "t1_z_disp.csv")
    ps, pulse = ff.table(ff.PULSE)
    r0x, r0z = 45.0, 147.0  # mm, forward and up
    if model:
        with open(model) as f:
            mrows = list(csv.reader(f))
        mi = {n: j for j, n in enumerate(mrows[0])}
        r = mrows[1]
        r0x = 1e3 * (float(r[mi["head.cg.pos.x"]]) - float(r[mi["t1.pos.x"]]))
        r0z = -1e3 * (float(r[mi["head.cg.pos.z"]]) - float(r[mi["t1.pos.z"]]))
    runs = [k for k in hx[0] if k.startswith("pid_")] + ["mean"]
    every = list(range(len(ts)))
    rebound = [k for k in every if 170.0 <= ts[k] <= 299.0]

    print("1. head x displacement channel against the double integral of the accelerations "
          "(mm, 0-299 ms)")
    print("run         relative to T1: rms   max     relative to the sled: rms   max")
    worst_t1, sled_lo, sled_hi = 0.0, None, None
    for c in runs:
        pc = "mean_of_runs" if c == "mean" else c
        a_sled = [ff.G * ff.interp(ps, [float(r[pc]) for r in pulse], t) for t in ts]
        a_head = [ff.G * float(r[c]) for r in ha]
        x_sled = ff.double_integral(ts, [h - s for h, s in zip(a_head, a_sled)])
        t1 = [float(r[c]) for r in tx]
        x_t1 = [x - t for x, t in zip(x_sled, t1)]
        chan = [float(r[c]) for r in hx]
        e1, m1 = rms_max(chan, x_t1, every)
        e2, m2 = rms_max(chan, x_sled, every)
        print(f"{c:10s}  {e1:20.1f} {m1:5.1f}   {e2:26.1f} {m2:5.1f}")
        if c != "mean":
            worst_t1 = max(worst_t1, e1)
            sled_lo = e2 if sled_lo is None else min(sled_lo, e2)
            sled_hi = e2 if sled_hi is None else max(sled_hi, e2)
    print(f"head x: relative to T1 within {worst_t1:.1f} mm rms in every run; relative to the "
          f"sled {sled_lo:.0f} to {sled_hi:.0f} mm rms")

    print(f"2. head CG - T1 motion over 170-299 ms against a rigid neck turned by the head "
          f"rotation (mm rms; r0 = {r0x:.0f} mm forward, {r0z:.0f} mm up)")
    print("run         z rel. to T1   z rel. to sled   x rel. to T1")
    zt1, zsled, xt1 = [], [], []
    for c in runs:
        rig_x, rig_z = [], []
        for r in hr:
            th = math.radians(float(r[c]))  # flexion +: the CG turns forward and down
            rig_x.append(r0x * math.cos(th) + r0z * math.sin(th) - r0x)
            rig_z.append(-r0x * math.sin(th) + r0z * math.cos(th) - r0z)
        z_rel = [float(r[c]) for r in hz]
        z_sled = [float(a[c]) - float(b[c]) for a, b in zip(hz, tz)]
        x_rel = [float(r[c]) for r in hx]
        e_zt1, _ = rms_max(z_rel, rig_z, rebound)
        e_zs, _ = rms_max(z_sled, rig_z, rebound)
        e_xt1, _ = rms_max(x_rel, rig_x, rebound)
        print(f"{c:10s}  {e_zt1:12.0f} {e_zs:16.0f} {e_xt1:14.0f}")
        if c != "mean":
            zt1.append(e_zt1)
            zsled.append(e_zs)
            xt1.append(e_xt1)
    print(f"head z against the rigid neck, 170-299 ms: relative to T1 {min(zt1):.0f} to "
          f"{max(zt1):.0f} mm rms, relative to the sled {min(zsled):.0f} to {max(zsled):.0f} mm "
          f"rms; head x relative to T1 {min(xt1):.0f} to {max(xt1):.0f} mm rms")
    if bound is not None:
        mean = [float(r["mean"]) for r in hx]
        rig = [r0x * math.cos(math.radians(float(r["mean"]))) +
               r0z * math.sin(math.radians(float(r["mean"]))) - r0x for r in hr]
        at_cut = ff.interp(ts, mean, cut) - ff.interp(ts, rig, cut)
        out = [mrows[0]]
        for r in mrows[1:]:
            t = 1e3 * float(r[mi["time"]])
            x = ff.interp(ts, mean, t) if t <= cut else at_cut + ff.interp(ts, rig, t)  # mm
            r = list(r)
            r[mi["head.cg.pos.x"]] = repr(float(r[mi["t1.pos.x"]]) + 1e-3 * (r0x + x))
            out.append(r)
        with open(bound, "w", newline="") as f:
            csv.writer(f, lineterminator="\n").writerows(out)
        print(f"wrote {bound}: head x relative to T1 = the volunteer mean to {cut:g} ms, then "
              f"the rigid turn by their head rotation")
    if check and worst_t1 >= 3.0:
        print(f"nbdl_head_reference.py: the head x channel misses the head-T1 double integral by "
              f"{worst_t1:.1f} mm rms (>= 3 mm)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
