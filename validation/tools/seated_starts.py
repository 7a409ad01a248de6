#!/usr/bin/env python3
"""The seated starts shipped in the FMU's resources/seated_starts (issue 23).

With posture maintenance the FMU starts from a seated equilibrium that it settles for (about a
second of work), unless a start of the same body and set-up is stored: in this process's cache,
in the directory of the parameter seated_start.store, or among the starts shipped in
resources/seated_starts (human/data/seated_starts in the project). This script settles every
load case of validation/cases/ that uses posture maintenance, afresh (seated_start.reuse off),
through `hbm run` of one communication step, and writes the starts to OUT:

    validation/tools/seated_starts.py --out human/data/seated_starts [--hbm build/bin/hbm]
    validation/tools/seated_starts.py --check human/data/seated_starts

--check settles them into a temporary directory and exits 1 unless it holds the same files, byte
for byte, as the directory given (the shipped starts are what this build settles). Cases whose
set-ups are the same (the integrator does not enter the key of an implicit settling) share one
file. After --out, rebuild the FMU (cmake --build build) to ship them.
"""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import store_check  # noqa: E402

ROOT = store_check.ROOT


def cases():
    d = os.path.join(ROOT, "validation", "cases")
    for name in sorted(os.listdir(d)):
        if not name.endswith(".json"):
            continue
        with open(os.path.join(d, name)) as f:
            case = json.load(f)
        if case.get("parameters", {}).get("posture_maintenance", "off") != "off":
            yield os.path.join(d, name), case


def settle_all(hbm, fmu, out):
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for path, case in cases():
            base = os.path.dirname(path)
            case["fmu"] = os.path.abspath(fmu) if fmu else os.path.normpath(os.path.join(base, case["fmu"]))
            for spec in case.get("inputs", {}).values():
                spec["file"] = os.path.normpath(os.path.join(base, spec["file"]))
            case["parameters"]["seated_start.reuse"] = "off"
            case["parameters"]["seated_start.store"] = os.path.abspath(out)
            case["stop_time"] = case.get("start_time", 0.0) + case["step"]
            tmp_case = os.path.join(tmp, os.path.basename(path))
            with open(tmp_case, "w") as f:
                json.dump(case, f)
            run = os.path.join(tmp, "run")
            subprocess.run([hbm, "run", tmp_case, "--out", run], check=True,
                           stdout=subprocess.DEVNULL)
            with open(os.path.join(run, "fmu.log")) as f:
                m = re.search(r"written to (\S+?\.hbmseat)", f.read())
            if not m:
                sys.exit(f"{path}: the FMU wrote no seated start (see {run}/fmu.log)")
            print(f"{os.path.relpath(path, ROOT)}: {os.path.basename(m.group(1))}")


def main():
    return store_check.main(
        __doc__, "seated starts", [".hbmseat"], lambda a, d: settle_all(a.hbm, a.fmu, d),
        "validation/tools/seated_starts.py --out human/data/seated_starts",
        lambda ap: ap.add_argument("--fmu", help="the FMU to settle with (default: each case's)"))


if __name__ == "__main__":
    sys.exit(main())
