#!/usr/bin/env python3
"""Do the NBDL head displacement channels agree with the head's own accelerometer?

usage: nbdl_free_flight.py [--model CHANNELS.csv] [--until MS]

Relative to the sled, a body moves as x_rel'' = a_body - a_sled (x forward, sled frame). Up to
about 100 ms the volunteers' heads are nearly upright (head rotation below 10 deg), so the head
x accelerometer (validation/data/nbdl_15g_frontal/, g) reads a_body along the sled's x, and the
head CG displacement it implies is

    x_pred(t) = integral_0^t integral_0^s (a_head(u) - a_sled(u)) du ds

with a_sled the load case's pulse (validation/cases/data/, reconstructed from the same runs' T1
channels: a_sled = a_T1 - x_T1''). For each volunteer run (with its own pulse) and the mean this
prints x_pred and the head x displacement channel at 50 .. 100 ms, and the time shift d (ms)
that fits the channel to the prediction best, x_chan(t + d) ~ x_pred(t) over the samples where
x_pred lies between 2 and 60 mm (--until: the last time used, 95 ms by default). d ~ 0 says the
head displacement channel, the head accelerometer and the pulse share a time base and frame; a
d of ten milliseconds or more says that they do not. The channel lags x_pred by 12 to 19 ms
because it is not the head's motion relative to the sled but relative to T1: x_pred - x_T1 (x_T1
the T1 x displacement channel; = the double integral of a_head - a_T1) meets it with d = 0 to
0.5 ms, printed as "d rel. T1" (and over the whole record by nbdl_head_reference.py). The same
is printed for the T1 x displacement against the pulse alone (T1 in free flight until its
harness loads it at about 50 ms: its channel must not lie ahead of a free body, x_chan <=
x_free), and, with --model, for the
model's head (head.cg.pos.x relative to the sled, J211) against its own prediction from
head.cg.acc.x|z turned into the sled's x, which a consistent solution meets with d = 0.

Python 3, no packages.
"""
import csv
import math
import os
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DATA = os.path.join(ROOT, "validation", "data", "nbdl_15g_frontal", "nbdl_15g_frontal_")
PULSE = os.path.join(ROOT, "validation", "cases", "data",
                     "nbdl_15g_frontal_sled_accel_derived_from_T1_approx.csv")
G = 9.80665  # m/s^2 per g


def table(path):
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")]
    r = list(csv.DictReader(rows))
    return [float(x["time_ms"]) for x in r], r


def interp(ts, xs, t):
    """Linear interpolation of xs(ts) at t (clamped at the ends)."""
    if t <= ts[0]:
        return xs[0]
    if t >= ts[-1]:
        return xs[-1]
    lo, hi = 0, len(ts) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid
        else:
            hi = mid
    f = (t - ts[lo]) / (ts[hi] - ts[lo])
    return xs[lo] * (1.0 - f) + xs[hi] * f


def double_integral(ts, a):
    """x (mm) at ts (ms) from a (m/s^2) by the trapezoid rule twice, at rest at ts[0]."""
    x, v, out = 0.0, 0.0, [0.0]
    for k in range(1, len(ts)):
        dt = 1e-3 * (ts[k] - ts[k - 1])
        v_new = v + 0.5 * dt * (a[k - 1] + a[k])
        x += 0.5 * dt * (v + v_new)
        v = v_new
        out.append(1e3 * x)
    return out


def best_shift(ts, chan, pred, until):
    """The shift d (ms, -40 .. 40 by 0.5) minimising sum (chan(t + d) - pred(t))^2 over the
    samples t <= until where 2 mm <= pred <= 60 mm; and that rms (mm)."""
    use = [k for k in range(len(ts)) if ts[k] <= until and 2.0 <= pred[k] <= 60.0]
    if not use:
        return None, None
    best = None
    for i in range(-80, 81):
        d = 0.5 * i
        e = sum((interp(ts, chan, ts[k] + d) - pred[k]) ** 2 for k in use) / len(use)
        if best is None or e < best[0]:
            best = (e, d)
    return best[1], best[0] ** 0.5


def main(argv):
    model, until = None, 95.0
    i = 1
    while i < len(argv):
        if argv[i] in ("-h", "--help"):
            print(__doc__)
            return 0
        if argv[i] == "--model" and i + 1 < len(argv):
            model = argv[i + 1]
            i += 2
        elif argv[i] == "--until" and i + 1 < len(argv):
            until = float(argv[i + 1])
            i += 2
        else:
            print(f"nbdl_free_flight.py: unknown argument '{argv[i]}' (see --help)",
                  file=sys.stderr)
            return 2
    ts, hx = table(DATA + "head_x_disp.csv")
    _, ha = table(DATA + "head_x_accel.csv")
    _, hr = table(DATA + "head_y_rotation.csv")
    _, tx = table(DATA + "t1_x_disp.csv")
    ps, pulse = table(PULSE)
    runs = [k for k in hx[0] if k.startswith("pid_")] + ["mean"]
    times = [50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
    print("head x (mm): the channel against the head accelerometer's prediction x_pred; "
          "free: a body in free flight (-pulse integrated twice); d: the channel's best shift")
    print("run        " + "".join(f"   {t:3.0f} ms chan/pred/free" for t in times) +
          "   d head (rms)   d rel. T1 (rms)   d T1 (rms)   rot at 100 ms")
    shifts, rel_shifts = [], []
    for c in runs:
        pc = "mean_of_runs" if c == "mean" else c
        a_sled = [G * interp(ps, [float(r[pc]) for r in pulse], t) for t in ts]
        a_head = [G * float(r[c]) for r in ha]
        pred = double_integral(ts, [ah - s for ah, s in zip(a_head, a_sled)])
        free = double_integral(ts, [-s for s in a_sled])
        chan = [float(r[c]) for r in hx]
        t1 = [float(r[c]) for r in tx]
        d, rms = best_shift(ts, chan, pred, until)
        d1, rms1 = best_shift(ts, t1, free, min(until, 55.0))
        dr, rmsr = best_shift(ts, chan, [p - x for p, x in zip(pred, t1)], until)
        shifts.append(d)
        rel_shifts.append(dr)
        cells = ""
        for t in times:
            k = ts.index(t)
            cells += f"   {chan[k]:6.1f}/{pred[k]:5.1f}/{free[k]:5.1f}"
        rot = float(hr[ts.index(100.0)][c])
        d1s = f"{d1:+5.1f} ({rms1:4.1f})" if d1 is not None else "   -"
        print(f"{c:10s}{cells}   {d:+5.1f} ({rms:4.1f})   {dr:+5.1f} ({rmsr:4.1f})      "
              f"{d1s}   {rot:5.1f} deg")
    runs_only, rel_only = shifts[:-1], rel_shifts[:-1]
    print(f"head x displacement channel lags its accelerometer's prediction by "
          f"{min(runs_only):.1f} to {max(runs_only):.1f} ms over the {len(runs_only)} runs "
          f"(mean curves {shifts[-1]:.1f} ms); read relative to T1 by {min(rel_only):.1f} to "
          f"{max(rel_only):.1f} ms (mean curves {rel_shifts[-1]:.1f} ms)")
    if model:
        with open(model) as f:
            rows = list(csv.DictReader(f))
        mt = [1e3 * float(r["time"]) for r in rows]
        # J211, x forward: head.cg.pos.x relative to the sled (m); head.cg.acc.x|z the head
        # accelerometer's specific force in the head's axes (m/s^2), turned into the sled's x
        # by the head's pitch a = head.angle.y as `hbm validate` does (gravity has no x
        # component in level sled axes, so this is the inertial acceleration along x); sled.acc.x
        # the pulse as applied (m/s^2): x_rel'' = a_x - sled.acc.x.
        x0 = float(rows[0]["head.cg.pos.x"])
        mchan = [1e3 * (float(r["head.cg.pos.x"]) - x0) for r in rows]
        macc = []
        for r in rows:
            a = float(r["head.angle.y"])
            ax = math.cos(a) * float(r["head.cg.acc.x"]) - math.sin(a) * float(r["head.cg.acc.z"])
            macc.append(ax - float(r["sled.acc.x"]))
        mpred = double_integral(mt, macc)
        d, rms = best_shift(mt, mchan, mpred, until)
        print(f"model: head x {', '.join(f'{interp(mt, mchan, t):.1f}' for t in times)} mm at "
              f"{', '.join(f'{t:.0f}' for t in times)} ms; best shift against its own "
              f"acceleration {d:+.1f} ms (rms {rms:.2f} mm)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
