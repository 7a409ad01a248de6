#!/usr/bin/env python3
"""Momentum balance of a run by body region and load group: what pushes each part of the body.

usage: impulse_balance.py CHANNELS.csv [--from MS] [--at MS ...] [--regions R,...] [--check TOL]

Reads the momentum channels of `hbm run` (channels.csv, J211 sled frame: x forward, z down):
momentum.<region>.x|z (N s, relative to the sled: the region's bodies' mass x centre-of-mass
velocity), force.<group>.<region>.x|z (N, the load group's external loads on the region's
bodies; gravity includes the sled's inertial load) and force.joints.<region>.x|z (N, what the
joints on the region's boundary transmit to it: constraint forces and the joint-space loads of
the joint resistance and posture maintenance). Newton's second law for each region:
dP/dt = sum of the groups' forces + the joints' (hbm/sim/occupant.hpp, OccupantEnergy::force).

Integrates each force over time from --from (default 0 ms; trapezoid over the record's samples)
into the impulse the group gave the region, and prints for each region and axis, at each time of
--at (default 50, 100, 150, 200, 250 ms and the end, those after --from), the change of the
region's momentum since --from, each group's impulse, the joints' and the residual (the change
less the impulses: the quadrature's error, a check of the tool, not of the model; the contacts'
fast parts make it large at a coarse record: on the NBDL case at 1 ms up to 40 N s on the arms
and 18 N s on the torso, at 0.1 ms ("step": 0.0001) 3.4 and 1.6 N s). The largest
impulse of a window names what drove the region's motion in it: e.g. --from 160 shows what
pushes the torso rearward in the rebound.

Regions: head, neck, torso, arms, legs (--regions to choose). --check TOL: exit status 1 if a
residual exceeds TOL (N s) at a printed time.
Python 3, no packages.
"""
import sys

from energy_balance import read  # the channels.csv reader (same folder)

REGIONS = ["head", "neck", "torso", "arms", "legs"]
GROUPS = ["gravity", "thorax", "restraints", "ports", "seat", "belts", "body_contact", "joints"]


def impulse(t, f, i0):
    """Cumulative trapezoid of f from sample i0 (0 before it)."""
    out = [0.0] * len(t)
    for i in range(i0 + 1, len(t)):
        out[i] = out[i - 1] + 0.5 * (f[i] + f[i - 1]) * (t[i] - t[i - 1])
    return out


def parse(argv):
    opts = {"from": 0.0, "at": [], "regions": REGIONS, "check": None}
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        return None
    opts["path"] = argv[1]
    i = 2
    while i < len(argv):
        a = argv[i]
        if a == "--at":
            i += 1
            while i < len(argv) and not argv[i].startswith("--"):
                opts["at"].append(float(argv[i]))
                i += 1
            continue
        if a in ("--from", "--regions", "--check") and i + 1 < len(argv):
            v = argv[i + 1]
            if a == "--from":
                opts["from"] = float(v)
            elif a == "--check":
                opts["check"] = float(v)
            else:
                opts["regions"] = v.split(",")
                bad = [r for r in opts["regions"] if r not in REGIONS]
                if bad:
                    raise SystemExit(f"impulse_balance.py: --regions: unknown region(s) {bad}; "
                                     f"known: {','.join(REGIONS)}")
            i += 2
            continue
        raise SystemExit(f"impulse_balance.py: unknown or incomplete option '{a}' (see --help)")
    return opts


def main(argv):
    opts = parse(argv)
    if opts is None:
        print(__doc__)
        return 2
    cols = read(opts["path"])
    t = cols.get("time")
    if t is None:
        raise SystemExit(f"impulse_balance.py: {opts['path']}: no 'time' column")
    missing = [f"momentum.{r}.x" for r in opts["regions"] if f"momentum.{r}.x" not in cols]
    missing += [f"force.{g}.{r}.x" for r in opts["regions"] for g in GROUPS
                if f"force.{g}.{r}.x" not in cols]
    if missing:
        raise SystemExit(f"impulse_balance.py: {opts['path']}: missing channels, e.g. "
                         f"{missing[0]} (run hbm run with \"outputs\": \"all\")")
    t0 = opts["from"] / 1000.0
    i0 = min(range(len(t)), key=lambda i: abs(t[i] - t0))
    at = opts["at"] or [50.0, 100.0, 150.0, 200.0, 250.0, 1000.0 * t[-1]]
    idx = []
    for ms in at:
        if ms / 1000.0 < t[i0] - 1e-12:
            continue
        idx.append(min(range(len(t)), key=lambda i: abs(t[i] - ms / 1000.0)))
    worst = 0.0
    print(f"{opts['path']}: impulses on each region since {1000.0 * t[i0]:.0f} ms "
          "(N s, J211 sled frame: x forward, z down)")
    for r in opts["regions"]:
        for axis in ("x", "z"):
            p = cols[f"momentum.{r}.{axis}"]
            rows = [(g, impulse(t, cols[f"force.{g}.{r}.{axis}"], i0)) for g in GROUPS]
            head = f"{r} {axis}".ljust(26) + "".join(f"{1000.0 * t[i]:9.0f}" for i in idx) + "  ms"
            print()
            print(head)
            print("momentum change".ljust(26) + "".join(f"{p[i] - p[i0]:9.2f}" for i in idx))
            for g, j in rows:
                print(f"  {g}".ljust(26) + "".join(f"{j[i]:9.2f}" for i in idx))
            res = [p[i] - p[i0] - sum(j[i] for _, j in rows) for i in idx]
            worst = max([worst] + [abs(x) for x in res])
            print("residual".ljust(26) + "".join(f"{x:9.2f}" for x in res) +
                  "  (change - sum of impulses: quadrature error)")
    if opts["check"] is not None and worst > opts["check"]:
        print(f"impulse_balance.py: residual {worst:.3g} N s exceeds {opts['check']:.3g} N s")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
