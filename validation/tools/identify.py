#!/usr/bin/env python3
"""Identify the lumped in-vivo spine laws on the NBDL 15 g volunteer tests (issue 22).

usage: identify.py [--case CASE.json] [--hbm HBM] [--out DIR] [--jobs N] [--budget N]
                   [--result FILE.json] [--start FILE.json] [--write-data FILE.json]
                   [--until MS]   (a what-if objective over 0 to MS ms; no --write-data)
       identify.py --from-result RESULT.json --write-data FILE.json

WHY. The spine's joint laws (human/data/joint_resistance/) come from cadaver segments tested
in vitro, quasi-statically. The paper's laws "represent the dynamic response and include
effects of muscular resistance in a global manner" (Happee et al. 1998, after Prasad & King
1974 and de Jager et al. 1996, whose neck was identified on these same NBDL tests); their values
were not available to this project. So the living spine's laws are identified here as the
in-vitro laws times factors, within bounds that keep them physiological (PARAMETERS below,
each with its reasoning), on the one volunteer case the project calibrates on.

OBJECTIVE (maximised). J = mean R - mean max(0, 0.70 - R): R the ISO/TS 18571 rating of each
of the 8 NBDL channels against the volunteer mean (hbm validate), equal weights, as issue 22
judges the model (mean R >= 0.80 with none below 0.70); the second term pulls up the channels
below 0.70.

METHOD. A compass (coordinate pattern) search in the parameters' normalised coordinates u in
[0, 1] (log scale for the factors, linear for the fractions): from the start, each coordinate
is tried at u +/- step (both runs at once); a better J is taken at once; after a sweep with no
gain the step halves, from 0.25 to below 1/32, or until the budget of model runs is spent.
Deterministic: the same model, case and start give the same result.

Every value it sets stays inside its bounds (by construction: u is clipped to [0, 1]). Writes
DIR/history.md (every run: parameters, the 8 R, J), and --result (default
DIR/result.json): the best parameters, their R, and the bounds and sources used; with
--write-data, the factors as the model's data file (format hbm.in_vivo_factors, e.g.
human/data/joint_resistance/in_vivo.json). The runs are `hbm run` of the case with
`resistance.laws` in_vitro (the factors are found relative to the cadaver laws) and the
parameters as FMU parameters (validation/tools/sensitivity.py). --start FILE: a result.json to
start from. --from-result RESULT: no runs, only --write-data from that result. Python 3, no
packages.
"""
import argparse
import concurrent.futures
import json
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sensitivity  # noqa: E402  (run, variant_case, CHANNELS)

ROOT = sensitivity.ROOT

# The free parameters: FMU parameter(s) set together, bounds, scale, and why those bounds.
DAMPING_WHY = ("lower 1: the in-vitro FSU damping (zeta = 0.2 of the shipped laws, Crisco et "
               "al. 2007, J Biomech 40:2767, an under-damped segment) is the least a living "
               "joint has; upper 20: zeta about 4, an over-damped joint. Muscle adds viscous "
               "resistance through its force-velocity relation (Hill 1938; the eccentric force "
               "rises to 2.3 times isometric within a fraction of the maximal velocity, Cole et "
               "al. 1996), which for the neck's muscles and the NBDL rates (up to 30 rad/s of "
               "head flexion) is of the order of the isometric moment per rad/s; an assumption "
               "of this project, no measured in-vivo value found")
STIFFNESS_WHY = ("lower 1: muscles add to the ligamentous spine's resistance, never subtract; "
                 "upper 5: the ligamentous cervical spine buckles under about 10 N (Panjabi et "
                 "al. 1998, Clin Biomech 13:11) where the living neck carries the 45 N head and "
                 "more, so the living spine is several times stiffer; the factor 5 is this "
                 "project's bound, not a measured value")
HYSTERESIS_WHY = ("0.2 to 0.8: the energy fraction lost in a loading-unloading cycle; "
                  "intervertebral discs and ligaments in vitro show loops of a few tens of "
                  "percent (Wilke 2017, Panjabi 2001, cited in human/data/joint_resistance/"
                  "SOURCE.md; the shipped laws assume 0.3), muscle lengthened and shortened "
                  "again (eccentric then concentric) returns far less than it took; the bounds "
                  "are this project's assumption")

PARAMETERS = [
    # name, FMU parameters, lower, upper, scale, shipped value, why
    ("cervical_rotation_stiffness", ["resistance.cervical_rotation.stiffness_scale"], 1.0, 5.0,
     "log", 1.0, STIFFNESS_WHY),
    ("cervical_rotation_damping", ["resistance.cervical_rotation.damping_scale"], 1.0, 20.0,
     "log", 1.0, DAMPING_WHY),
    ("cervical_translation_stiffness", ["resistance.cervical_translation.stiffness_scale"], 1.0,
     5.0, "log", 1.0, STIFFNESS_WHY),
    ("cervical_translation_damping", ["resistance.cervical_translation.damping_scale"], 1.0,
     20.0, "log", 1.0, DAMPING_WHY),
    ("thoracic_rotation_stiffness", ["resistance.thoracic_rotation.stiffness_scale"], 1.0, 5.0,
     "log", 1.0, STIFFNESS_WHY),
    ("thoracic_rotation_damping", ["resistance.thoracic_rotation.damping_scale"], 1.0, 20.0,
     "log", 1.0, DAMPING_WHY),
    ("thoracolumbar_translation_damping", ["resistance.thoracic_translation.damping_scale",
                                           "resistance.lumbar_translation.damping_scale"],
     1.0, 20.0, "log", 1.0, DAMPING_WHY),
    ("lumbar_rotation_stiffness", ["resistance.lumbar_rotation.stiffness_scale"], 1.0, 5.0,
     "log", 1.0, STIFFNESS_WHY),
    ("lumbar_rotation_damping", ["resistance.lumbar_rotation.damping_scale"], 1.0, 20.0, "log",
     1.0, DAMPING_WHY),
    ("spine_hysteresis", ["resistance.lumbar_rotation.hysteresis",
                          "resistance.lumbar_translation.hysteresis",
                          "resistance.thoracic_rotation.hysteresis",
                          "resistance.thoracic_translation.hysteresis",
                          "resistance.cervical_rotation.hysteresis",
                          "resistance.cervical_translation.hysteresis"],
     0.2, 0.8, "lin", 0.3, HYSTERESIS_WHY),
]

PENALTY_FLOOR = 0.70


def value_of(p, u):
    _, _, lo, hi, scale, _, _ = p
    u = min(1.0, max(0.0, u))
    return lo * (hi / lo) ** u if scale == "log" else lo + u * (hi - lo)


def u_of(p, x):
    _, _, lo, hi, scale, _, _ = p
    u = math.log(x / lo) / math.log(hi / lo) if scale == "log" else (x - lo) / (hi - lo)
    return min(1.0, max(0.0, u))


def objective(chans):
    rs = [chans[c] for c in sensitivity.CHANNELS]
    mean = sum(rs) / len(rs)
    short = sum(max(0.0, PENALTY_FLOOR - r) for r in rs) / len(rs)
    return mean - short, mean, min(rs)


def overrides(u):
    ov = {}
    for p, ui in zip(PARAMETERS, u):
        x = round(value_of(p, ui), 4)
        for key in p[1]:
            ov[key] = x
    return ov


def data_file(result):
    """The hbm.in_vivo_factors file of a result (human/data/joint_resistance/in_vivo.json)."""
    regions = {}
    for key, x in result["fmu_parameters"].items():
        _, region, field = key.split(".")
        field = {"stiffness_scale": "stiffness", "damping_scale": "damping"}.get(field, field)
        regions.setdefault(region, {"stiffness": 1.0, "damping": 1.0})[field] = x
    return {
        "format": "hbm.in_vivo_factors",
        "version": 1,
        "description": "Lumped in-vivo factors of the spine's joint laws (muscles included, as "
                       "the paper's laws): per region, the in-vitro laws' loads times stiffness, "
                       "their damping times damping, their hysteresis energy fraction set to "
                       "hysteresis. Written by validation/tools/identify.py.",
        "source": f"identified on {result['case']} ({result['runs']} runs; objective "
                  f"{result['objective']}; mean R {result['start']['mean_R']} at the search's start, "
                  f"{result['mean_R']} with these); the bounds and their reasons: "
                  "validation/identification/result.json and SOURCE.md there",
        "regions": regions,
    }


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sensitivity.common_arguments(ap, "identification")
    ap.add_argument("--budget", type=int, default=150)
    for opt in ("--result", "--start", "--write-data", "--from-result"):
        ap.add_argument(opt, type=os.path.abspath)
    a = ap.parse_args(argv[1:])
    case_path, hbm, out, jobs, budget = a.case, a.hbm, a.out, a.jobs, a.budget
    result_path, start_path, data_path, from_result = a.result, a.start, a.write_data, a.from_result
    if a.until and data_path:
        print("identify.py: --until is a what-if (the criterion rates the whole record); it "
              "does not write --write-data", file=sys.stderr)
        return 2
    if from_result:
        if not data_path:
            print("identify.py: --from-result needs --write-data", file=sys.stderr)
            return 2
        with open(from_result) as f:
            result = json.load(f)
        with open(data_path, "w") as f:
            json.dump(data_file(result), f, indent=2)
            f.write("\n")
        print(f"wrote {data_path}")
        return 0
    result_path = result_path or os.path.join(out, "result.json")
    with open(case_path) as f:
        base = json.load(f)
    base.setdefault("parameters", {})["resistance.laws"] = "in_vitro"
    for p in PARAMETERS:
        for key in p[1]:
            if key in base.get("parameters", {}):
                print(f"identify.py: the case sets '{key}' itself; identify on a case without "
                      "it", file=sys.stderr)
                return 2
    os.makedirs(out, exist_ok=True)
    u = [u_of(p, p[5]) for p in PARAMETERS]
    if start_path:
        with open(start_path) as f:
            st = json.load(f)["parameters"]
        u = [u_of(p, st[p[0]]) for p in PARAMETERS]

    cache, history = {}, []

    def evaluate_many(points):
        todo = []
        for pt in points:
            key = tuple(round(x, 6) for x in pt)
            if key not in cache and key not in [k for k, _ in todo]:
                todo.append((key, pt))
        todo = todo[:max(0, budget - len(history))]

        def one(item):
            key, pt = item
            name = f"run_{len(cache) + todo.index(item):03d}"
            r = sensitivity.run(hbm, name, sensitivity.variant_case(base, case_path,
                                                                     overrides(pt)), out, a.until)
            shutil.rmtree(os.path.join(out, name), ignore_errors=True)
            return key, pt, r

        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as ex:
            done = list(ex.map(one, todo))
        for key, pt, (_, chans, err) in done:
            if chans is None:
                cache[key] = (-1e9, None)
                history.append((pt, None, "FAILED: " + " / ".join(err or [])))
            else:
                j, _, _ = objective(chans)
                cache[key] = (j, chans)
                history.append((pt, chans, ""))
        return [cache.get(tuple(round(x, 6) for x in pt), (-1e9, None)) for pt in points]

    (best_j, best_chans), = evaluate_many([u])
    if best_chans is None:
        print("identify.py: the start fails to run", file=sys.stderr)
        return 1
    start_j, start_chans = best_j, best_chans
    step = 0.25
    while step >= 1.0 / 32.0 and len(history) < budget:
        improved = False
        for k in range(len(PARAMETERS)):
            if len(history) >= budget:
                break
            cand = []
            for d in (+step, -step):
                v = list(u)
                v[k] = min(1.0, max(0.0, v[k] + d))
                if v[k] != u[k]:
                    cand.append(v)
            if not cand:
                continue
            res = evaluate_many(cand)
            jbest, ibest = max((r[0], n) for n, r in enumerate(res))
            if jbest > best_j + 1e-4:
                best_j, best_chans, u = jbest, res[ibest][1], cand[ibest]
                improved = True
                print(f"  {PARAMETERS[k][0]} -> {value_of(PARAMETERS[k], u[k]):.4g}: "
                      f"J {best_j:.4f} (mean R {objective(best_chans)[1]:.4f}), "
                      f"{len(history)} runs", flush=True)
        if not improved:
            step /= 2.0
            print(f"  step {step:.4f}, {len(history)} runs", flush=True)

    names = [p[0] for p in PARAMETERS]
    lines = ["| run | " + " | ".join(names) + " | " + " | ".join(sensitivity.CHANNELS) +
             " | mean | J |", "|" + "---|" * (len(names) + len(sensitivity.CHANNELS) + 3)]
    for n, (pt, chans, err) in enumerate(history):
        vals = " | ".join(f"{value_of(p, x):.3g}" for p, x in zip(PARAMETERS, pt))
        if chans is None:
            lines.append(f"| {n} | {vals} | {err} |")
            continue
        j, mean, _ = objective(chans)
        lines.append(f"| {n} | {vals} | " +
                     " | ".join(f"{chans[c]:.3f}" for c in sensitivity.CHANNELS) +
                     f" | {mean:.3f} | {j:.4f} |")
    with open(os.path.join(out, "history.md"), "w") as f:
        f.write("\n".join(lines) + "\n")

    best = {p[0]: round(value_of(p, x), 4) for p, x in zip(PARAMETERS, u)}
    result = {
        "objective": "J = mean R - mean max(0, 0.70 - R) over the 8 NBDL channels (ISO/TS "
                     "18571 R against the volunteer mean, hbm validate)" +
                     (f", rated from 0 to {a.until:g} ms only (--until)" if a.until else ""),
        "case": os.path.relpath(case_path, ROOT),
        "runs": len(history),
        "parameters": best,
        "fmu_parameters": overrides(u),
        "ratings": {c: round(best_chans[c], 4) for c in sensitivity.CHANNELS},
        "mean_R": round(objective(best_chans)[1], 4),
        "J": round(best_j, 4),
        "start": {"ratings": {c: round(start_chans[c], 4) for c in sensitivity.CHANNELS},
                  "mean_R": round(objective(start_chans)[1], 4), "J": round(start_j, 4)},
        "bounds": {p[0]: {"fmu_parameters": p[1], "lower": p[2], "upper": p[3], "scale": p[4],
                          "shipped": p[5], "why": p[6]} for p in PARAMETERS},
    }
    os.makedirs(os.path.dirname(result_path), exist_ok=True)
    with open(result_path, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")
    if data_path:
        with open(data_path, "w") as f:
            json.dump(data_file(result), f, indent=2)
            f.write("\n")
        print(f"wrote {data_path}")
    print(f"J {start_j:.4f} -> {best_j:.4f}, mean R {result['start']['mean_R']:.4f} -> "
          f"{result['mean_R']:.4f} after {len(history)} runs; wrote {result_path} and "
          f"{os.path.join(out, 'history.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
