#!/usr/bin/env python3
"""Aggregates DIR/*/results.json (runs named NAME-sSEED) into Markdown tables: for each
configuration, the mean over seeds with a 95% percentile-bootstrap interval of that mean,
per object first, then pooled (naming the objects the pool holds). Objects on which every
orientation is optimal (null statistics, docs/evaluation.md) are listed as such, never pooled.

  aggregate.py [DIR]      (default runs/reproduce)
  aggregate.py --clutter [DIR]   (default runs/clutter: scripts/clutter.sh's table)
  aggregate.py --beyond [DIR]    (default runs/beyond: scripts/beyond.sh's table)
  aggregate.py --self-test
"""
import csv
import glob
import json
import os
import random
import re
import statistics
import sys

RESAMPLES = 10000


def bootstrap_mean(values, resamples=RESAMPLES, seed=12345):
    """Mean of `values` and the 2.5% and 97.5% percentiles of the means of `resamples`
    resamples with replacement (a fixed seed: the same runs give the same table)."""
    values = [v for v in values if v is not None]
    if not values:
        return None
    n = len(values)
    mean = sum(values) / n
    rng = random.Random(seed)
    means = sorted(sum(values[rng.randrange(n)] for _ in range(n)) / n for _ in range(resamples))
    lo = means[int(0.025 * (resamples - 1))]
    hi = means[int(round(0.975 * (resamples - 1)))]
    return mean, lo, hi


def cell(values):
    b = bootstrap_mean(values)
    if b is None:
        return "n/a"
    mean, lo, hi = b
    n = len([v for v in values if v is not None])
    return f"{mean:.3g} [{lo:.3g}, {hi:.3g}] (n={n})"


def trial_facts(path):
    """What the claims need from a run's trials.csv beyond results.json: per training pass the
    share of training grasps that asked for new features, and the median servoing error (m) of
    the test rows."""
    facts = {"new_feature_share": {}, "test_centring_median_m": None, "dead_band": {}}
    if not os.path.exists(path):
        return facts
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    per_pass = {}
    centring = []
    for r in rows:
        if r["phase"] == "train" and r.get("train_pass"):
            per_pass.setdefault(int(r["train_pass"]), []).append(r["new_features"] == "1")
        if r["phase"] == "test" and r["controller"] == "vision":
            centring.append(float(r["hand_center_error_m"]))
    facts["new_feature_share"] = {p: sum(v) / len(v) for p, v in per_pass.items()}
    facts["dead_band"] = dead_band(rows)
    if centring:
        facts["test_centring_median_m"] = statistics.median(centring)
    return facts


DEAD_BAND_BINS = [(0, 1), (1, 2), (2, 3), (3, 6), (6, 45)]


def signed_to_face(deg, yaw):
    """Signed distance (deg) from `deg` to the nearest of yaw + k 90, in [-45, 45)."""
    return (deg - yaw + 45.0) % 90.0 - 45.0


def dead_band(rows):
    """The controller's stop rule seen in the training signal: for 2-finger box training grasps,
    by how far the start was from the nearest face normal (bins of DEAD_BAND_BINS, deg), the mean
    final offset from that normal, signed positive towards the start's side. 0 means the
    controller found the normal; the start's own offset means it never turned."""
    out = {}
    for lo, hi in DEAD_BAND_BINS:
        vals = []
        for r in rows:
            if r["phase"] != "train" or r["object"] != "box" or r["fingers"] != "2":
                continue
            yaw = float(r["object_yaw_deg"])
            start = signed_to_face(float(r["initial_orientation_deg"]), yaw)
            if not lo <= abs(start) < hi:
                continue
            final = signed_to_face(float(r["final_orientation_deg"]), yaw)
            vals.append(final if start >= 0 else -final)
        out[(lo, hi)] = sum(vals) / len(vals) if vals else None
    return out


def load(root):
    groups = {}
    for path in sorted(glob.glob(os.path.join(root, "*", "results.json"))):
        name = os.path.basename(os.path.dirname(path))
        match = re.match(r"^(.*)-s(\d+)$", name)
        key, seed = (match.group(1), int(match.group(2))) if match else (name, None)
        with open(path) as f:
            results = json.load(f)
        results["_trials"] = trial_facts(os.path.join(os.path.dirname(path), "trials.csv"))
        groups.setdefault(key, []).append((seed, results))
    return groups


def seeds_of(runs):
    return ",".join(str(s) for s, _ in sorted(runs, key=lambda x: (x[0] is None, x[0])))


def box_stat(runs, stat):
    return [((r["summary"].get("per_object") or {}).get("box") or {}).get(stat) for _, r in runs]


def claims(groups):
    """The tables of the paper's claims (docs/evaluation.md, "The paper's claims")."""
    out = []
    te_keys = [k for k in groups if re.match(r"^te-\w+-n\d+-t\d+$", k)]
    if te_keys:
        out.append("### Error threshold t_e (test median error vs oracle, deg)")
        out.append("")
        tes = sorted({int(re.search(r"-t(\d+)$", k).group(1)) for k in te_keys})
        out.append("| object, training noise | " + " | ".join(f"t_e = {t}" for t in tes) + " |")
        out.append("|---|" + "---|" * len(tes))
        cases = sorted({re.sub(r"-t\d+$", "", k) for k in te_keys})
        for case in cases:
            _, obj, noise = case.split("-")
            cells = []
            for t in tes:
                runs = groups.get(f"{case}-t{t}", [])
                vals = [((r["summary"].get("per_object") or {}).get(obj) or {}).get("median_error_deg")
                        for _, r in runs]
                cells.append(cell(vals))
            out.append(f"| {obj}, {noise[1:]} deg | " + " | ".join(cells) + " |")
        out.append("")
    for key in sorted(k for k in groups if k.startswith("testout-")):
        runs = groups[key]
        out.append(f"### Outliers in the test set ({key}, seeds {seeds_of(runs)})")
        out.append("")
        out.append("| outliers among test rows | share of poor recommendations on outliers | correct rate |")
        out.append("|---|---|---|")
        n = [x / y if y else None for x, y in zip(box_stat(runs, "outliers"), box_stat(runs, "trials"))]
        out.append(f"| {cell(n)} | {cell(box_stat(runs, 'poor_on_outliers'))} | "
                   f"{cell(box_stat(runs, 'correct_rate'))} |")
        out.append("")
    curve = [k for k in groups if re.match(r"^curve-box-p\d+-m\d+$", k)]
    if curve:
        out.append("### Learning curve (box, test median error vs oracle, deg; share of training grasps that asked for new features, per pass)")
        out.append("")
        out.append("| training scenes per fold | passes | test median error | correct rate | new features, pass 1 | new features, pass 2 |")
        out.append("|---|---|---|---|---|---|")
        for key in sorted(curve, key=lambda k: tuple(int(x) for x in re.findall(r"\d+", k))[::-1]):
            runs = groups[key]
            p, m = re.findall(r"\d+", key)
            share = [[r["_trials"]["new_feature_share"].get(q) for _, r in runs] for q in (1, 2)]
            out.append(f"| {m} | {p} | {cell(box_stat(runs, 'median_error_deg'))} | "
                       f"{cell(box_stat(runs, 'correct_rate'))} | {cell(share[0])} | "
                       f"{cell(share[1]) if p == '2' else ''} |")
        out.append("")
    band = [k for k in groups if re.match(r"^te-box-n\d+-t15$", k)]
    for key in sorted(band):
        runs = groups[key]
        out.append(f"### The stop rule in the training signal ({key}, box training grasps, 2 fingers)")
        out.append("")
        out.append("| start's distance to the nearest face normal (deg) | final offset from it, towards the start's side (deg) |")
        out.append("|---|---|")
        for b in DEAD_BAND_BINS:
            out.append(f"| {b[0]}-{b[1]} | {cell([r['_trials']['dead_band'].get(b) for _, r in runs])} |")
        out.append("")
    noise = sorted((int(re.search(r"r(\d+)$", k).group(1)), k) for k in groups
                   if re.match(r"^noise-box-r\d+$", k))
    if noise:
        out.append("### Image noise (box, 2 fingers)")
        out.append("")
        out.append("| render.noise | test median error vs oracle (deg) | correct rate | centring error, test median (mm) |")
        out.append("|---|---|---|---|")
        for level, key in noise:
            runs = groups[key]
            centring = [r["_trials"]["test_centring_median_m"] for _, r in runs]
            centring = [None if c is None else 1000 * c for c in centring]
            out.append(f"| {level} | {cell(box_stat(runs, 'median_error_deg'))} | "
                       f"{cell(box_stat(runs, 'correct_rate'))} | {cell(centring)} |")
        out.append("")
    return out


def report(groups):
    out = []
    out.append("Mean over seeds [95% bootstrap interval of the mean] (n = seeds).")
    out.append("")
    out.append("| run | seeds | object | median error (deg) | correct rate | recommended |")
    out.append("|---|---|---|---|---|---|")
    for key, runs in sorted(groups.items()):
        seeds = ",".join(str(s) for s, _ in sorted(runs, key=lambda x: (x[0] is None, x[0])))
        objs = []
        for _, r in runs:
            for o in r["summary"].get("per_object", {}):
                if o not in objs:
                    objs.append(o)
        for o in objs:
            st = [r["summary"]["per_object"].get(o) for _, r in runs]
            if all(x is None for x in st):
                out.append(f"| {key} | {seeds} | {o} | every orientation optimal: not scored | | |")
                continue
            st = [x for x in st if x is not None]
            out.append(f"| {key} | {seeds} | {o} | {cell([x['median_error_deg'] for x in st])} | "
                       f"{cell([x['correct_rate'] for x in st])} | "
                       f"{cell([x.get('recommended_rate') for x in st])} |")
        if len(objs) > 1:
            s = [r["summary"] for _, r in runs]
            pool = sorted({o for x in s for o in x.get("pooled_objects", [])})
            out.append(f"| {key} | {seeds} | pooled {'+'.join(pool)} | "
                       f"{cell([x['test_median_error_deg'] for x in s])} | "
                       f"{cell([x['test_correct_rate'] for x in s])} | "
                       f"{cell([x.get('test_recommended_rate') for x in s])} |")
    out.append("")
    # stable is n/a for runs with grasp.hold_test = false (stability not measured).
    out.append("| run | controller | object | mu0 median | single-probe | >20 probes | probes median "
               "| stable |")
    out.append("|---|---|---|---|---|---|---|---|")
    for key, runs in sorted(groups.items()):
        ctrls = sorted({c for _, r in runs for c in r["controllers"]})
        for c in ctrls:
            objs = sorted({o for _, r in runs for o in r["controllers"].get(c, {}).get("per_object", {})})
            for o in objs:
                st = [r["controllers"][c]["per_object"][o] for _, r in runs if c in r["controllers"]]
                out.append(f"| {key} | {c} | {o} | {cell([x['mu0_median'] for x in st])} | "
                           f"{cell([x['single_probe_fraction'] for x in st])} | "
                           f"{cell([x['over20_fraction'] for x in st])} | "
                           f"{cell([x['probes_median'] for x in st])} | "
                           f"{cell([x.get('stable_fraction') for x in st])} |")
    out.append("")
    out += claims(groups)
    out.append("| run | object | fingers chosen (2 / 3), summed over seeds |")
    out.append("|---|---|---|")
    for key, runs in sorted(groups.items()):
        objs = sorted({o for _, r in runs for o in r["summary"].get("finger_choice", {})})
        for o in objs:
            fc = [r["summary"]["finger_choice"][o] for _, r in runs if o in r["summary"]["finger_choice"]]
            out.append(f"| {key} | {o} | {sum(x['2'] for x in fc)} / {sum(x['3'] for x in fc)} |")
    return "\n".join(out) + "\n"


CLUTTER_CONTROLLERS = ["vision", "native2", "native3"]


def clutter_facts(rows):
    """Per (controller, object) of a run's test rows (crossval test phase): the shares and
    medians the clutter table reports, from trials.csv. Rows whose simulation failed a health
    check are left out of the grasp statistics (as in results.json), never of the counts."""
    out = {}
    groups = {}
    for r in rows:
        if r["phase"] != "test":
            continue
        groups.setdefault((r["controller"], r["object"]), []).append(r)
    for key, rs in groups.items():
        healthy = [r for r in rs if not r["sim_warning"]]
        scored = [r for r in healthy if r["error_deg"] != ""]
        measured = [r for r in healthy if r["stable"] != ""]
        probes = [int(r["probes"]) for r in healthy]
        out[key] = {
            "grasps": len(rs),
            "correct_rate": (sum(r["correct"] == "1" for r in scored) / len(scored)) if scored else None,
            "median_error_deg": statistics.median(float(r["error_deg"]) for r in scored) if scored else None,
            "probes_median": statistics.median(probes) if probes else None,
            "single_probe": (sum(p == 1 for p in probes) / len(probes)) if probes else None,
            "stable": (sum(r["stable"] == "1" for r in measured) / len(measured)) if measured else None,
            "met_neighbour": (sum(int(r["blocked_descents"]) > 0 for r in healthy) / len(healthy)) if healthy else None,
            "never_started": (sum(int(r["blocked_descents"]) > 0 and r["probes"] == r["blocked_descents"]
                                  for r in healthy) / len(healthy)) if healthy else None,
            "centring_mm": statistics.median(1000 * float(r["hand_center_error_m"]) for r in healthy) if healthy else None,
            "sim_warnings": len(rs) - len(healthy),
        }
    return out


def clutter_report(root):
    """scripts/clutter.sh's table: runs clutter-nN-sSEED, per object and controller first, the
    mean over seeds [95% bootstrap interval] of each run's statistic."""
    runs = {}
    for path in sorted(glob.glob(os.path.join(root, "clutter-n*-s*", "trials.csv"))):
        match = re.match(r"^clutter-n(\d+)-s(\d+)$", os.path.basename(os.path.dirname(path)))
        if not match or not os.path.exists(os.path.join(os.path.dirname(path), "results.json")):
            continue
        with open(path, newline="") as f:
            facts = clutter_facts(list(csv.DictReader(f)))
        runs.setdefault(int(match.group(1)), []).append((int(match.group(2)), facts))
    out = ["Mean over seeds [95% bootstrap interval of the mean] (n = seeds); test grasps of "
           "cross-validation, per object and controller. centring: median distance (mm) of the "
           "hand from the object's centre.", ""]
    out.append("| objects per scene | object | controller | seeds | correct rate | median error (deg) "
               "| probes median | single probe | stable | lowered onto a neighbour | never started "
               "| centring (mm) | sim warnings |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in sorted(runs):
        objects = sorted({o for _, f in runs[n] for (_, o) in f})
        for o in objects:
            for c in CLUTTER_CONTROLLERS:
                st = [f.get((c, o)) for _, f in runs[n]]
                st = [x for x in st if x is not None]
                if not st:
                    continue
                seeds = ",".join(str(s) for s, _ in sorted(runs[n]))
                pred = lambda k: cell([x[k] for x in st]) if c == "vision" else ""
                out.append(f"| {n} | {o} | {c} | {seeds} | {pred('correct_rate')} | "
                           f"{pred('median_error_deg')} | {cell([x['probes_median'] for x in st])} | "
                           f"{cell([x['single_probe'] for x in st])} | {cell([x['stable'] for x in st])} | "
                           f"{cell([x['met_neighbour'] for x in st])} | "
                           f"{cell([x['never_started'] for x in st])} | "
                           f"{cell([x['centring_mm'] for x in st])} | {sum(x['sim_warnings'] for x in st)} |")
    return "\n".join(out) + "\n"


BEYOND_STATS = [("probes_median", "probes median", 1), ("single_probe_fraction", "single probe", 1),
                ("mu0_median", "mu0 median", 1), ("stable_fraction", "stable", 1),
                ("final_hand_error_median_m", "hand error (mm)", 1000),
                ("recommended_hand_error_median_m", "recommended (mm)", 1000),
                ("recommended_azimuth_error_median_deg", "recommended azimuths (deg)", 1)]


def beyond_report(root):
    """scripts/beyond.sh's table: runs beyond-MODE-sSEED, per object and controller (test grasps
    of cross-validation, results.json), the mean over seeds [95% bootstrap interval] of each
    run's statistic. The native rows of every mode are the same grasps (the setting changes only
    vision grasps), so they are listed once, from the first mode. The recommended position is
    shown for the configuration mode only: orientation-only grasps do not start from it.
    Groups: beyond-MODE (built-ins), beyond-meshes-MODE and beyond-paper-MODE, learned apart."""
    groups = {k: v for k, v in load(root).items() if k.startswith("beyond-")}
    out = ["Mean over seeds [95% bootstrap interval of the mean] (n = seeds); per object and "
           "controller; hand error: median distance of the palm axis at the end from the best "
           "position (the point under the centre of mass), recommended: the same for the "
           "recommended position; recommended azimuths: the median of each grasp's largest "
           "distance between a recommended finger azimuth and the oracle's placement.", ""]
    out.append("| object | controller | seeds | " + " | ".join(h for _, h, _ in BEYOND_STATS) + " |")
    out.append("|---|---|---|" + "---|" * len(BEYOND_STATS))
    objects = sorted({o for runs in groups.values() for _, r in runs
                      for c in r["controllers"].values() for o in c.get("per_object", {})})
    keys = sorted(groups)
    for o in objects:
        rows = []
        first = True
        for key in keys:
            for c in ["native2", "native3", "vision"]:
                if c != "vision" and not first:
                    continue
                st = [(seed, r["controllers"][c]["per_object"][o]) for seed, r in groups[key]
                      if c in r["controllers"] and o in r["controllers"][c].get("per_object", {})]
                if not st:
                    continue
                mode = key[len('beyond-'):].replace('meshes-', '').replace('paper-', '')
                name = c if c != "vision" else f"vision, {mode}"
                seeds = ",".join(str(seed) for seed, _ in sorted(st, key=lambda x: (x[0] is None, x[0])))
                cells = []
                for stat, _, scale in BEYOND_STATS:
                    if stat.startswith("recommended_") and name != "vision, configuration":
                        cells.append("")
                        continue
                    vals = [x.get(stat) for _, x in st]
                    vals = [None if v is None else scale * v for v in vals]
                    cells.append(cell(vals) if any(v is not None for v in vals) else "")
                rows.append(f"| {o} | {name} | {seeds} | " + " | ".join(cells) + " |")
                if c == "vision":
                    first = False
        out += rows
    return "\n".join(out) + "\n"


def self_test():
    # Known answers: a constant sample has a zero-width interval at its value; the mean is exact;
    # the interval of a spread sample contains the mean and lies within the sample's range; a
    # larger sample of the same spread has a narrower interval.
    assert bootstrap_mean([]) is None
    assert bootstrap_mean([2.5] * 7) == (2.5, 2.5, 2.5)
    mean, lo, hi = bootstrap_mean(list(range(1, 11)))
    assert mean == 5.5 and 1 <= lo < 5.5 < hi <= 10, (mean, lo, hi)
    # The mean of n uniform draws on 1..10 has sd sqrt(8.25 / n): 95% of it within about
    # +-1.96 sd, i.e. +-1.78 for n = 10.
    assert abs((hi - lo) / 2 - 1.96 * (8.25 / 10) ** 0.5) < 0.3, (lo, hi)
    _, lo40, hi40 = bootstrap_mean(list(range(1, 11)) * 4)
    assert hi40 - lo40 < hi - lo
    assert bootstrap_mean([1.0, None, 3.0])[0] == 2.0
    # The signed distance to the nearest face normal, and the dead band's sign convention: a
    # start 1.5 deg below a normal that ends 0.5 deg below it is +0.5 (towards the start's side).
    assert abs(signed_to_face(101.5, 10.0) - 1.5) < 1e-9
    assert abs(signed_to_face(5.0, 10.0) + 5.0) < 1e-9
    assert abs(signed_to_face(55.0, 10.0) + 45.0) < 1e-9
    row = {"phase": "train", "object": "box", "fingers": "2", "object_yaw_deg": "10",
           "initial_orientation_deg": "8.5", "final_orientation_deg": "9.5"}
    assert abs(dead_band([row])[(1, 2)] - 0.5) < 1e-9 and dead_band([row])[(0, 1)] is None
    # The clutter facts, counted by hand: two healthy test grasps of the box (one correct, one
    # lowered onto a neighbour twice before it started, one that never started) and a warned one.
    def test_row(**kw):
        r = {"phase": "test", "controller": "vision", "object": "box", "error_deg": "2.0",
             "correct": "1", "probes": "1", "stable": "1", "blocked_descents": "0",
             "hand_center_error_m": "0.002", "sim_warning": ""}
        r.update(kw)
        return r
    facts = clutter_facts([test_row(), test_row(error_deg="30.0", correct="0", probes="5",
                                                blocked_descents="2", stable="0",
                                                hand_center_error_m="0.004"),
                           test_row(probes="3", blocked_descents="3", error_deg="", correct="",
                                    stable="0"),
                           test_row(sim_warning="runaway"), test_row(phase="train")])
    f = facts[("vision", "box")]
    assert f["grasps"] == 4 and f["sim_warnings"] == 1, f
    assert f["correct_rate"] == 0.5 and f["median_error_deg"] == 16.0, f
    assert f["probes_median"] == 3 and abs(f["single_probe"] - 1 / 3) < 1e-12, f
    assert abs(f["met_neighbour"] - 2 / 3) < 1e-12 and abs(f["never_started"] - 1 / 3) < 1e-12, f
    assert abs(f["stable"] - 1 / 3) < 1e-12 and f["centring_mm"] == 2.0, f
    # The beyond table, from two seeds' results.json written here: the mean of 2 and 4 probes is
    # 3, the hand error is shown in mm, and a native row is listed once although two modes hold it.
    import tempfile
    with tempfile.TemporaryDirectory() as root:
        for mode in ("configuration", "orientation"):
            for seed, probes in ((101, 2), (102, 4)):
                d = os.path.join(root, f"beyond-{mode}-s{seed}")
                os.makedirs(d)
                stats = {"probes_median": probes, "single_probe_fraction": 0.5, "mu0_median": 0.02,
                         "stable_fraction": 1.0, "final_hand_error_median_m": 0.003,
                         "recommended_hand_error_median_m": 0.007,
                         "recommended_azimuth_error_median_deg": 12.0}
                ctrl = {c: {"per_object": {"hammer": dict(stats)}} for c in ("native2", "vision")}
                with open(os.path.join(d, "results.json"), "w") as f:
                    json.dump({"controllers": ctrl, "summary": {}}, f)
        lines = beyond_report(root).splitlines()
        native = [l for l in lines if "| native2 |" in l]
        vision = [l for l in lines if "| vision," in l]
        assert len(native) == 1 and len(vision) == 2, lines
        assert "| 3 [2, 4] (n=2) |" in native[0] and "| 3 [3, 3] (n=2) |" in native[0], native
        assert vision[0].startswith("| hammer | vision, configuration | 101,102 |"), vision
        # The recommended position and azimuths only where the grasp started from them: 7 mm
        # and 12 degrees, the last two columns.
        assert vision[0].endswith("| 7 [7, 7] (n=2) | 12 [12, 12] (n=2) |"), vision
        assert vision[1].endswith("|  |  |") and native[0].endswith("|  |  |"), (vision, native)
    print("aggregate self-test: passed")


if __name__ == "__main__":
    if sys.argv[1:] == ["--self-test"]:
        self_test()
    elif sys.argv[1:2] == ["--beyond"]:
        sys.stdout.write(beyond_report(sys.argv[2] if len(sys.argv) > 2 else "runs/beyond"))
    elif sys.argv[1:2] == ["--clutter"]:
        sys.stdout.write(clutter_report(sys.argv[2] if len(sys.argv) > 2 else "runs/clutter"))
    else:
        sys.stdout.write(report(load(sys.argv[1] if len(sys.argv) > 1 else "runs/reproduce")))
