#!/usr/bin/env python3
"""Aggregates runs/reproduce/*/results.json into a Markdown summary: median and range over seeds."""
import glob
import json
import os
import re
import statistics
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "runs/reproduce"
groups = {}
for path in sorted(glob.glob(os.path.join(root, "*", "results.json"))):
    name = os.path.basename(os.path.dirname(path))
    key = re.sub(r"-s\d+$", "", name)
    with open(path) as f:
        groups.setdefault(key, []).append(json.load(f))


def spread(values):
    values = [v for v in values if v is not None]
    if not values:
        return "n/a"
    return f"{statistics.median(values):.3g} [{min(values):.3g}, {max(values):.3g}]"


print("| run | seeds | test median error (deg) | test correct rate | recommended |")
print("|---|---|---|---|---|")
for key, runs in sorted(groups.items()):
    s = [r["summary"] for r in runs]
    print(f"| {key} | {len(runs)} | {spread([x['test_median_error_deg'] for x in s])} | "
          f"{spread([x['test_correct_rate'] for x in s])} | {spread([x.get('test_recommended_rate') for x in s])} |")

print()
print("| run | controller | object | mu0 median | single-probe | >20 probes | probes median |")
print("|---|---|---|---|---|---|---|")
for key, runs in sorted(groups.items()):
    ctrls = sorted({c for r in runs for c in r["controllers"]})
    for c in ctrls:
        objs = sorted({o for r in runs for o in r["controllers"].get(c, {}).get("per_object", {})})
        for o in objs:
            st = [r["controllers"][c]["per_object"][o] for r in runs if c in r["controllers"]]
            print(f"| {key} | {c} | {o} | {spread([x['mu0_median'] for x in st])} | "
                  f"{spread([x['single_probe_fraction'] for x in st])} | "
                  f"{spread([x['over20_fraction'] for x in st])} | {spread([x['probes_median'] for x in st])} |")

print()
print("| run | object | fingers chosen (2 / 3), summed over seeds |")
print("|---|---|---|")
for key, runs in sorted(groups.items()):
    objs = sorted({o for r in runs for o in r["summary"].get("finger_choice", {})})
    for o in objs:
        two = sum(r["summary"]["finger_choice"][o]["2"] for r in runs if o in r["summary"]["finger_choice"])
        three = sum(r["summary"]["finger_choice"][o]["3"] for r in runs if o in r["summary"]["finger_choice"])
        print(f"| {key} | {o} | {two} / {three} |")
