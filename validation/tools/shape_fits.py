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
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import store_check  # noqa: E402

PRESETS = ["5F", "50M", "95M"]


def fit_all(hbm, out):
    os.makedirs(out, exist_ok=True)
    for p in PRESETS:
        r = subprocess.run([hbm, "model", "--preset", p, "--write-shape-fits", out], check=True,
                           capture_output=True, text=True)
        print(f"{p}: {r.stdout.strip().split(': ')[-1]}")


def main():
    return store_check.main(__doc__, "shape fits and volume integrals", [".json"],
                            lambda a, d: fit_all(a.hbm, d),
                            "validation/tools/shape_fits.py --out human/data/shape_fits")


if __name__ == "__main__":
    sys.exit(main())
