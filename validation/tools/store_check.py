"""What both store tools do (seated_starts.py, shape_fits.py): compute a store into a directory
(--out, the stale files removed first), or compute it afresh into a temporary one and compare it
with a stored one file for file and byte for byte (--check)."""
import argparse
import filecmp
import os
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def same_store(fresh, stored, suffixes, rerecord):
    """True if `fresh` and `stored` hold the same files ending in one of `suffixes`, byte for
    byte; prints each file's verdict, and `rerecord` (the command) when they differ."""
    def files(d):
        return sorted(f for f in os.listdir(d) if f.endswith(tuple(suffixes)))
    want, have = files(fresh), files(stored)
    ok = want == have
    if not ok:
        print(f"the stores differ in their files: computed {want}, stored {have}")
    for f in sorted(set(want) & set(have)):
        same = filecmp.cmp(os.path.join(fresh, f), os.path.join(stored, f), shallow=False)
        print(f"{f}: {'the same' if same else 'DIFFERS from the fresh result'}")
        ok = ok and same
    if not ok:
        print(f"re-record with: {rerecord}")
    return ok


def main(doc, what, suffixes, compute, rerecord, add_arguments=None):
    """The command line of a store tool: compute(args, directory) fills a directory."""
    ap = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawTextHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--out", help=f"directory the {what} are written to")
    g.add_argument("--check", help=f"directory of {what} to compare with")
    ap.add_argument("--hbm", default=os.path.join(ROOT, "build", "bin", "hbm"))
    if add_arguments:
        add_arguments(ap)
    a = ap.parse_args()
    if a.out:
        if os.path.isdir(a.out):  # the stale files go: only the current ones stay
            for f in os.listdir(a.out):
                if f.endswith(tuple(suffixes)):
                    os.remove(os.path.join(a.out, f))
        compute(a, a.out)
        n = len([f for f in os.listdir(a.out) if f.endswith(tuple(suffixes))])
        print(f"wrote {n} files ({what}) to {a.out}")
        return 0
    with tempfile.TemporaryDirectory() as fresh:
        compute(a, fresh)
        return 0 if same_store(fresh, a.check, suffixes, rerecord) else 1
