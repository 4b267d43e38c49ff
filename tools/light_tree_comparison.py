#!/usr/bin/python3
"""The path tracer's light choice, by power or through the light tree, on generated scenes of 100k emitters.

    tools/light_tree_comparison.py BUILD/manylight OUT_DIR [--size 128] [--seconds 20] [--reference-seconds 300] [--quick]

Two scenes of many emissive triangles (tools/make_lantern_field.py: 100k small lanterns over a field,
each point lit by those near it; tools/make_dense_mesh.py --emissive: a glowing 100k-triangle floor under
a ceiling light that carries most of the power). Per scene: a reference (`manylight reference`, its own
estimated relMSE beside it), then `--method pt --light-sampler power` and `... tree` given the same wall
time, each against the reference; and the time the tree would take to reach the power sampler's error,
from relMSE falling as 1 / time (both are unbiased: their variance falls so).

Writes OUT_DIR/results.json (every render's stats in OUT_DIR) and OUT_DIR/results.md, the table; the
scenes go to OUT_DIR/scenes/ (left out of the repository).
--quick: 32², 2000 lanterns, 2 s (a check that the tool works, not a measurement). --reuse: keep the
renders and references already in OUT_DIR (results.json names the references' methods and errors).
"""
import argparse
import json
import os
import re
import subprocess
import sys

from manylight_runs import ROOT, compare, run_render, write_results  # noqa: E402

SCENES = [("lanterns", "lantern field (100k lanterns)", "make_lantern_field.py", "--lights {n}"),
          ("glowing-floor", "glowing floor under a ceiling light (100k + 2 emitters)", "make_dense_mesh.py", "--emissive --triangles {n}")]


def reference(binary, scene, exr, size, seconds):
    """`manylight reference`; returns (its method's arguments, its estimated relMSE)."""
    out = subprocess.run([binary, "reference", scene, "-o", exr, "--time", str(seconds), "--width", str(size),
                          "--height", str(size), "--seed", "99"], check=True, capture_output=True, text=True).stdout
    match = re.search(r"reference: (.*), \d+ iterations, .* estimated relMSE ([0-9.e+-]+)", out)
    return match.group(1), float(match.group(2))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--seconds", type=float, default=20)
    parser.add_argument("--reference-seconds", type=float, default=300)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--reuse", action="store_true")
    a = parser.parse_args()
    size, seconds, ref_seconds, emitters = (32, 2, 4, 2000) if a.quick else (a.size, a.seconds, a.reference_seconds, 100000)
    a.out_dir = os.path.abspath(a.out_dir)  # run_render resolves relative scene paths against scenes/
    os.makedirs(a.out_dir, exist_ok=True)
    earlier = {}
    if a.reuse and os.path.exists(os.path.join(a.out_dir, "results.json")):
        with open(os.path.join(a.out_dir, "results.json")) as f:
            earlier = {e["scene"]: e for e in json.load(f)["scenes"]}
    results = {"size": size, "seconds": seconds, "scenes": []}
    table = [f"{size}², `--method pt`, {seconds:g} s each; relMSE against the reference. The last column: "
             "the wall time at which the sampler's relMSE would equal the power sampler's, as relMSE × time stays "
             "constant for an unbiased estimator.", "",
             "| scene | light choice | spp in the time | relMSE | mean ratio (r/g/b) | time to the power sampler's error |",
             "|---|---|---:|---:|---|---:|"]
    for tag, label, script, script_args in SCENES:
        scene = os.path.join(a.out_dir, "scenes", tag + ".gltf")  # generated again by each run: not kept
        os.makedirs(os.path.dirname(scene), exist_ok=True)
        subprocess.run([sys.executable, os.path.join(ROOT, "tools", script), scene] + script_args.format(n=emitters).split(),
                       check=True, stdout=subprocess.DEVNULL)
        ref_exr = os.path.join(a.out_dir, tag + "-reference.exr")
        if label in earlier and os.path.exists(ref_exr):
            ref_method, ref_error = earlier[label]["reference"], earlier[label]["reference_estimated_rel_mse"]
        else:
            ref_method, ref_error = reference(a.binary, scene, ref_exr, size, ref_seconds)
        entry = {"scene": label, "reference": ref_method, "reference_estimated_rel_mse": ref_error, "samplers": []}
        power = None
        for sampler in ("power", "tree"):
            path = os.path.join(a.out_dir, f"{tag}-{sampler}")
            common = f"--method pt --light-sampler {sampler} --width {size} --height {size} --seed 3"
            if a.reuse and os.path.exists(path + ".json") and os.path.exists(path + ".exr"):
                with open(path + ".json") as f:
                    s = json.load(f)
            else:
                s = run_render(a.binary, scene, path + ".exr", path + ".json", f"{common} --time {seconds}")
            c = compare(a.binary, path + ".exr", ref_exr)
            row = {"sampler": sampler, "spp": s["samples_per_pixel"], "wall_ms": s["wall_ms"], "rel_mse": c["rel_mse"],
                   "mean_ratio": c["mean_ratio"]}
            power = power or row
            row["time_to_power_error_ms"] = row["wall_ms"] * row["rel_mse"] / power["rel_mse"]
            entry["samplers"].append(row)
            ratio = "/".join(f"{r:.3f}" for r in c["mean_ratio"])
            table.append(f"| {label} | {sampler} | {s['samples_per_pixel']} | {c['rel_mse']:.3g} | {ratio} | "
                         f"{row['time_to_power_error_ms'] / 1e3:.1f} s |")
        results["scenes"].append(entry)
        table.append(f"| {label} | reference: `{ref_method}` | | estimated {ref_error:.2g} | | |")
    write_results(a.out_dir, results, table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
