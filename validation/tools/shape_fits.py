#!/usr/bin/env python3
"""The skin shape fits shipped in the FMU's resources/shape_fits (issue 23).

Building a body fits the skin's shape to its size twice (its own fit and its sex's neck
reference body's), about a third of the model's construction. A fit found in the model data's
store (human/data/shape_fits in the project, resources/shape_fits in the FMU) is read instead,
bit for bit the fit (hbm/body/shape_store.hpp). This script fits the presets afresh and writes
their fits to OUT:

    validation/tools/shape_fits.py --out human/data/shape_fits [--hbm build/bin/hbm]
    validation/tools/shape_fits.py --check human/data/shape_fits

--check fits them into a temporary directory and exits 1 unless it holds the same files, byte
for byte, as the directory given. After --out, rebuild the FMU (cmake --build build).
"""
import argparse
import filecmp
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PRESETS = ["5F", "50M", "95M"]


def fit_all(hbm, out):
    os.makedirs(out, exist_ok=True)
    for p in PRESETS:
        r = subprocess.run([hbm, "model", "--preset", p, "--write-shape-fits", out], check=True,
                           capture_output=True, text=True)
        print(f"{p}: {r.stdout.strip().split(': ')[-1]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--out", help="directory the fits are written to")
    g.add_argument("--check", help="directory of fits to compare with")
    ap.add_argument("--hbm", default=os.path.join(ROOT, "build", "bin", "hbm"))
    a = ap.parse_args()
    if a.out:
        if os.path.isdir(a.out):  # the stale fits go
            for f in os.listdir(a.out):
                if f.endswith(".json"):
                    os.remove(os.path.join(a.out, f))
        fit_all(a.hbm, a.out)
        n = len([f for f in os.listdir(a.out) if f.endswith(".json")])
        print(f"wrote {n} files (shape fits and volume integrals) to {a.out}")
        return 0
    with tempfile.TemporaryDirectory() as fresh:
        fit_all(a.hbm, fresh)
        want = sorted(f for f in os.listdir(fresh) if f.endswith(".json"))
        have = sorted(f for f in os.listdir(a.check) if f.endswith(".json"))
        ok = want == have
        if not ok:
            print(f"the fits differ in their files: fitted {want}, stored {have}")
        for f in sorted(set(want) & set(have)):
            same = filecmp.cmp(os.path.join(fresh, f), os.path.join(a.check, f), shallow=False)
            print(f"{f}: {'the same' if same else 'DIFFERS from a fresh fit'}")
            ok = ok and same
        if not ok:
            print("re-record with: validation/tools/shape_fits.py --out human/data/shape_fits")
        return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
