#!/usr/bin/env python3
"""The NBDL case's ratings under parameter variants: a sensitivity table.

usage: sensitivity.py [--case CASE.json] [--hbm HBM] [--out DIR] [--jobs N] [--until MS]
                      NAME:KEY=VALUE[,KEY=VALUE...] ...

Each variant is the case (default validation/cases/nbdl_15g_frontal.json) with the given FMU
parameters overridden (values as in a load case file: a number or a text), run by `hbm run` and
rated by `hbm validate --channels-from` (ISO/TS 18571 against the volunteer mean, the 8
channels). A variant "base" (no override) is always run first. Prints one row per variant: R per
channel, the mean R and the lowest, and the change of the mean against the base; writes the
table to DIR/sensitivity.md too. Example:

  validation/tools/sensitivity.py floor:floor=plane pretension:belts.pretension=100

The runs are independent processes, at most N at once (default 2). Python 3, no packages.
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
CHANNELS = ["head_x_disp", "head_z_disp", "head_y_rotation", "head_x_accel", "t1_x_disp",
            "t1_z_disp", "t1_y_rotation", "head_y_angular_accel"]


def parse_value(text):
    try:
        return float(text) if re.fullmatch(r"[-+0-9.eE]+", text) else text
    except ValueError:
        return text


def variant_case(base, case_path, overrides):
    """The case with absolute paths (it is written elsewhere) and the overrides applied."""
    here = os.path.dirname(os.path.abspath(case_path))
    c = json.loads(json.dumps(base))
    c["fmu"] = os.path.normpath(os.path.join(here, c["fmu"]))
    for inp in c.get("inputs", {}).values():
        if isinstance(inp, dict) and "file" in inp:
            inp["file"] = os.path.normpath(os.path.join(here, inp["file"]))
    for k, v in overrides.items():
        c["parameters"][k] = v
    return c


def run(hbm, name, case, out, until=None):
    d = os.path.join(out, name)
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "case.json")
    with open(path, "w") as f:
        json.dump(case, f, indent=2)
    r = subprocess.run([hbm, "run", path, "--out", d], capture_output=True, text=True)
    if r.returncode != 0:
        return name, None, (r.stdout + r.stderr).strip().splitlines()[-3:]
    window = ["--until", f"{until:g}"] if until else []
    r = subprocess.run([hbm, "validate", "--case", "nbdl_15g_frontal", "--json", "--channels-from",
                        os.path.join(d, "channels.csv"), "--out", os.path.join(d, "report")] +
                       window, capture_output=True, text=True)
    if r.returncode not in (0, 1):
        return name, None, (r.stdout + r.stderr).strip().splitlines()[-3:]
    j = json.loads(r.stdout)
    sec = next(x for x in j["cases"] if x.get("case") == "nbdl_15g_frontal")
    chans = {c["channel"]: c["model"]["overall"] for c in sec["channels"]}
    return name, chans, None


def common_arguments(ap, out_name):
    """The options sensitivity.py and identify.py share: --case, --hbm, --out, --jobs, --until."""
    ap.add_argument("--case", type=os.path.abspath,
                    default=os.path.join(ROOT, "validation", "cases", "nbdl_15g_frontal.json"))
    ap.add_argument("--hbm", type=os.path.abspath, default=os.path.join(ROOT, "build", "bin", "hbm"))
    ap.add_argument("--out", type=os.path.abspath, default=os.path.join(ROOT, "build", out_name))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--until", type=float, metavar="MS",
                    help="rate from the start to MS ms only (hbm validate --until: a what-if)")


def variant(text):
    """NAME:KEY=VALUE[,KEY=VALUE...] -> (NAME, {KEY: value})."""
    m = re.fullmatch(r"([A-Za-z0-9_.+-]+):(.+)", text)
    if not m:
        raise argparse.ArgumentTypeError(f"'{text}' is not NAME:KEY=VALUE[,KEY=VALUE...]")
    ov = {}
    for kv in m.group(2).split(","):
        if "=" not in kv:
            raise argparse.ArgumentTypeError(f"'{kv}' in '{text}' is not KEY=VALUE")
        k, v = kv.split("=", 1)
        ov[k] = parse_value(v)
    return m.group(1), ov


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    common_arguments(ap, "sensitivity")
    ap.add_argument("variants", nargs="*", type=variant, metavar="NAME:KEY=VALUE[,...]")
    a = ap.parse_args(argv[1:])
    case_path, hbm, out, jobs = a.case, a.hbm, a.out, a.jobs
    variants = [("base", {})] + a.variants
    with open(case_path) as f:
        base = json.load(f)
    os.makedirs(out, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = [ex.submit(run, hbm, n, variant_case(base, case_path, ov), out, a.until)
                for n, ov in variants]
        results = [f.result() for f in futs]
    head = "| variant | overrides | " + " | ".join(CHANNELS) + " | mean | lowest | d mean |"
    lines = [head, "|" + "---|" * (len(CHANNELS) + 5)]
    base_mean = None
    for (name, ov), (_, chans, err) in zip(variants, results):
        o = ", ".join(f"{k}={v}" for k, v in ov.items()) or "-"
        if chans is None:
            lines.append(f"| {name} | {o} | FAILED: {' / '.join(err)} |")
            continue
        rs = [chans[c] for c in CHANNELS]
        mean = sum(rs) / len(rs)
        if base_mean is None:
            base_mean = mean
        lines.append(f"| {name} | {o} | " + " | ".join(f"{r:.3f}" for r in rs) +
                     f" | {mean:.3f} | {min(rs):.3f} | {mean - base_mean:+.3f} |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out, "sensitivity.md"), "w") as f:
        f.write(text)
    print(text, end="")
    return 0 if all(r[1] is not None for r in results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
