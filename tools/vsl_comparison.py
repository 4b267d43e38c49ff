#!/usr/bin/python3
"""Virtual spherical lights against the point-light compromises, and the path tracer.

    tools/vsl_comparison.py BUILD/manylight OUT_DIR [--quick]

Per scene (the kitchen and the concert hall), at one light count: VPLs with the automatic clamp, VPLs
with diffuse-only emission (clamped too: the seed's "practical version"), VSLs, VSLs clustered by
row-column sampling, and the path-traced reference, side by side. Each render's wall time comes from its
own stats (--stats), its error (relMSE) and energy (mean ratio per channel) from `manylight compare`
against the reference. Writes OUT_DIR/results.json, OUT_DIR/results.md (the table docs/measurements.md shows),
OUT_DIR/<scene>-<method>.png and OUT_DIR/<scene>-side-by-side.png. --quick: small settings (a check
that the tool works, not a measurement).
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

from manylight_runs import compare, run_render, write_results  # noqa: E402

SCENES = [("kitchen", "kitchen.gltf"), ("concert-hall", "concert-hall.gltf")]


def methods(lights, reference_spp):
    n = " --lights %d" % lights
    return [
        ("vpl-clamped", "VPLs, clamped", "--method vpl" + n),
        ("vpl-diffuse", "VPLs, diffuse emission", "--method vpl --vpl-emission diffuse" + n),
        ("vsl", "VSLs", "--method vsl" + n),
        ("mrcs-vsl", "VSLs, row-column sampling", "--method mrcs --light-model vsl --rows 256 --columns 1024" + n),
        ("reference", "path tracer (reference)", "--method pt --spp %d" % reference_spp),
    ]


def render(binary, out_dir, name, scene, args, size):
    exr = os.path.join(out_dir, name + ".exr")
    s = run_render(binary, scene, exr, exr[:-4] + ".json", args + " --width %d --height %d" % size)
    return {"exr": exr, "png": exr[:-4] + ".png", "args": args, "wall_ms": s["wall_ms"],
            "method_stats": s["method_stats"]}


def error_and_energy(binary, image, reference):
    d = compare(binary, image, reference)
    return {"rel_mse": d["rel_mse"], "mean_ratio": d["mean_ratio"]}


def side_by_side(path, scene_title, runs):
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 2.9))
    for ax, (title, run) in zip(axes, runs):
        ax.imshow(mpimg.imread(run["png"]), interpolation="nearest")
        caption = title + "\n%.1f s" % (run["wall_ms"] / 1000)
        if "rel_mse" in run:
            caption += ", relMSE %.3f, energy %.2f" % (run["rel_mse"], sum(run["mean_ratio"]) / 3)
        ax.set_title(caption, fontsize=8)
        ax.axis("off")
    fig.suptitle(scene_title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--quick", action="store_true")
    a = parser.parse_args()
    os.makedirs(a.out_dir, exist_ok=True)
    size, lights, spp = ((32, 24), 512, 32) if a.quick else ((128, 96), 4096, 2048)
    results = {"size": size, "lights": lights, "reference_spp": spp, "scenes": {}}
    table = ["| scene | method | wall time | relMSE | energy (r, g, b) / reference |", "|---|---|---|---|---|"]
    for scene_name, scene in SCENES:
        print(scene_name, flush=True)
        runs = []
        for key, title, args in methods(lights, spp):
            runs.append((key, title, render(a.binary, a.out_dir, scene_name + "-" + key, scene, args, size)))
        reference = runs[-1][2]
        for key, title, run in runs[:-1]:
            run.update(error_and_energy(a.binary, run["exr"], reference["exr"]))
        results["scenes"][scene_name] = {key: run for key, _, run in runs}
        for key, title, run in runs:
            error = "%.4f" % run["rel_mse"] if "rel_mse" in run else "(reference)"
            energy = ", ".join("%.3f" % r for r in run["mean_ratio"]) if "mean_ratio" in run else "1"
            table.append("| %s | %s | %.1f s | %s | %s |" % (scene_name, title, run["wall_ms"] / 1000, error, energy))
        side_by_side(os.path.join(a.out_dir, scene_name + "-side-by-side.png"), scene_name,
                     [(title, run) for _, title, run in runs])
    write_results(a.out_dir, results, table)


if __name__ == "__main__":
    main()
