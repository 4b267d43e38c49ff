#!/usr/bin/python3
"""The many-light families against brute force on the same light set: time and error of each.

    tools/family_comparison.py BUILD/manylight OUT_DIR [--size 128] [--lights 100000] [--quick]

Per scene (the Cornell box from camera 1, the glossy corner light): brute force (`--method vpl`: every
pixel gathers every light), row-column sampling (`mrcs`, 256 rows, 1024 columns), lightcuts (2 % and
5 % error bounds) and stochastic lightcuts (cuts of 16, 32, 64 and 256 clusters), all on one light set (the
same --lights and --seed: the same light paths) with `--direct-samples 4`. Each family's error is its
relMSE against the brute-force image (`manylight compare`): what the selection adds to the light set's
own error, which every family shares. Speed-up: brute force's wall time over the family's.

Writes OUT_DIR/results.json (every render's stats in OUT_DIR) and OUT_DIR/results.md, the table.
--quick: 16², 2048 lights (a check that the tool works, not a measurement).
"""
import argparse
import json
import os
import sys

from manylight_runs import compare, run_render, write_results  # noqa: E402

FAMILIES = [
    ("mrcs", "row-column sampling, 256 rows, 1024 columns", "--method mrcs --rows 256 --columns 1024"),
    ("lightcuts-2", "lightcuts, 2 % bound", "--method lightcuts --cut-error 0.02"),
    ("lightcuts-5", "lightcuts, 5 % bound", "--method lightcuts --cut-error 0.05"),
    ("slc-16", "stochastic lightcuts, 16 clusters", "--method stochastic-lightcuts --cut-size 16"),
    ("slc-32", "stochastic lightcuts, 32 clusters", "--method stochastic-lightcuts --cut-size 32"),
    ("slc-64", "stochastic lightcuts, 64 clusters", "--method stochastic-lightcuts --cut-size 64"),
    ("slc-256", "stochastic lightcuts, 256 clusters", "--method stochastic-lightcuts --cut-size 256"),
]
SCENES = [("cornell-box.gltf", 1, "Cornell box, camera 1"), ("corner-light.gltf", 0, "corner light (glossy)")]


def cut_size(stats):
    for key in ("lightcuts", "stochastic_lightcuts"):
        if key in stats:
            return stats[key]["mean_cut"]
    return None


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--lights", type=int, default=100000)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--reuse-brute-force", action="store_true",
                        help="keep the brute-force renders already in OUT_DIR (they take minutes)")
    a = parser.parse_args()
    size, lights = (16, 2048) if a.quick else (a.size, a.lights)
    os.makedirs(a.out_dir, exist_ok=True)
    results = {"size": size, "lights": lights, "scenes": []}
    table = [f"{size}², {lights} lights, `--direct-samples 4`; relMSE against brute force on the same light set.", "",
             "| scene | method | wall | faster than brute force | relMSE | mean cut |", "|---|---|---:|---:|---:|---:|"]
    for scene, camera, label in SCENES:
        common = f"--width {size} --height {size} --direct-samples 4 --camera {camera} --lights {lights}"
        tag = scene.split(".")[0]
        path = lambda name: os.path.join(a.out_dir, f"{tag}-{name}")  # noqa: E731
        if a.reuse_brute_force and os.path.exists(path("brute") + ".json") and os.path.exists(path("brute") + ".exr"):
            with open(path("brute") + ".json") as f:
                brute = json.load(f)
        else:
            brute = run_render(a.binary, scene, path("brute") + ".exr", path("brute") + ".json", f"--method vpl {common}")
        entry = {"scene": label, "brute_wall_ms": brute["wall_ms"], "families": []}
        table.append(f"| {label} | brute force | {brute['wall_ms'] / 1e3:.1f} s | 1× | 0 | |")
        for name, title, args in FAMILIES:
            s = run_render(a.binary, scene, path(name) + ".exr", path(name) + ".json", f"{args} {common}")
            error = compare(a.binary, path(name) + ".exr", path("brute") + ".exr")["rel_mse"]
            speedup = brute["wall_ms"] / s["wall_ms"]
            cut = cut_size(s["method_stats"])
            entry["families"].append({"name": name, "title": title, "args": args, "wall_ms": s["wall_ms"],
                                      "rel_mse": error, "speedup_wall": speedup, "mean_cut": cut})
            table.append(f"| {label} | {title} | {s['wall_ms'] / 1e3:.1f} s | {speedup:.1f}× | {error:.3g} | "
                         f"{'' if cut is None else f'{cut:.0f}'} |")
            print(f"  {label}: {title}: {s['wall_ms'] / 1e3:.1f} s, {speedup:.1f}x, relMSE {error:.3g}", flush=True)
        results["scenes"].append(entry)
    write_results(a.out_dir, results, table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
