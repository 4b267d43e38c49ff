#!/usr/bin/python3
"""Row-column sampling against brute force, and how its time grows.

    tools/row_column_bench.py BUILD/manylight OUT_DIR [--quick]

1. Brute force (`--method vpl`, or `vsl` with --light-model vsl) and row-column sampling (`--method mrcs`,
   of the same light model) on the same light set (same --lights and --seed: the same light paths), per scene: wall and GPU time of each, and the relMSE of
   row-column sampling against the brute-force image (`manylight compare`).
2. Growth: row-column sampling's time per stage (and peak device memory) as the light count grows at
   fixed rows and columns; its time and error against the brute-force render as the column count, and
   as the row count, grow at the brute-force render's light count.

Writes OUT_DIR/results.json and OUT_DIR/growth.png (and .svg). Every number comes from the renders' own
stats (--stats). --quick runs small settings (a check that the tool works, not a measurement).
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from manylight_runs import compare, run_render  # noqa: E402


def render(binary, out_dir, name, scene, args, reuse=False):
    exr = os.path.join(out_dir, name + ".exr")
    stats = os.path.join(out_dir, name + ".json")
    if reuse and os.path.exists(stats) and os.path.exists(exr):
        with open(stats) as f:
            s = json.load(f)
    else:
        s = run_render(binary, scene, exr, stats, args)
    passes = {p["name"]: p["gpu_ms"] for p in s["passes"]}
    return {"exr": exr, "args": args, "wall_ms": s["wall_ms"], "gpu_ms": s["gpu_ms_total"], "passes": passes,
            "method_stats": s["method_stats"], "peak_device_memory_bytes": s["peak_device_memory_bytes"]}


def rel_mse(binary, image, reference):
    return compare(binary, image, reference)["rel_mse"]


def stage_times(run):
    p = run["passes"]
    return {"lights_ms": p.get("generate_vpls", 0.0), "rows_ms": p.get("gather_rows", 0.0),
            "clustering_ms": run["method_stats"].get("clustering_ms", 0.0),
            "columns_ms": p.get("render_shadow_maps", 0.0) + p.get("gather_vpls", 0.0),
            "near_field_ms": p.get("gather_near", 0.0), "wall_ms": run["wall_ms"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--size", type=int, help="image width and height (default 64; --quick: 16)")
    parser.add_argument("--comparisons-only", action="store_true", help="leave out the growth runs")
    parser.add_argument("--scenes", choices=["both", "cornell", "corner", "kitchen", "concert"], default="both",
                        help="the comparisons' scenes: both = the Cornell box and corner-light (the growth runs "
                             "need the Cornell box's)")
    parser.add_argument("--light-model", choices=["vpl", "vsl"], default="vpl",
                        help="point lights (brute force: --method vpl) or virtual spherical lights (--method vsl)")
    parser.add_argument("--reuse-brute-force", action="store_true",
                        help="keep the brute-force renders already in OUT_DIR (they take minutes)")
    a = parser.parse_args()
    if a.scenes == "corner" and not a.comparisons_only:
        parser.error("the growth runs are measured against the Cornell box's brute-force render: add --comparisons-only")
    os.makedirs(a.out_dir, exist_ok=True)
    q = a.quick
    size = a.size or (16 if q else 64)
    lights = 2048 if q else 100000
    rows, columns = (32, 64) if q else (256, 1024)
    common = f"--width {size} --height {size} --direct-samples 4"
    results = {"size": size, "lights": lights, "rows": rows, "columns": columns, "comparisons": [], "growth": {}}

    print("brute force against row-column sampling", flush=True)
    scenes = [("cornell-box.gltf", 1, "cornell camera 1"), ("corner-light.gltf", 0, "corner-light (glossy)"),
              ("kitchen.gltf", 0, "kitchen (glossy, anisotropic)"), ("concert-hall.gltf", 0, "concert hall (glossy)")]
    scenes = [x for x in scenes if (a.scenes == "both" and x[0][:6] in ("cornel", "corner")) or x[0].startswith(a.scenes)]
    results["light_model"] = a.light_model
    for scene, camera, label in scenes:
        base = f"{common} --camera {camera} --lights {lights}"
        tag = scene.split(".")[0] + ("-vsl" if a.light_model == "vsl" else "")
        brute = render(a.binary, a.out_dir, f"{tag}-brute", scene, f"--method {a.light_model} {base}", a.reuse_brute_force)
        mrcs = render(a.binary, a.out_dir, f"{tag}-mrcs", scene,
                      f"--method mrcs --light-model {a.light_model} {base} --rows {rows} --columns {columns}")
        error = rel_mse(a.binary, mrcs["exr"], brute["exr"])
        results["comparisons"].append({"scene": label, "brute": brute, "mrcs": mrcs, "rel_mse": error,
                                       "speedup_wall": brute["wall_ms"] / mrcs["wall_ms"]})
        print(f"  {label}: brute {brute['wall_ms'] / 1e3:.1f} s, mrcs {mrcs['wall_ms'] / 1e3:.1f} s, "
              f"{brute['wall_ms'] / mrcs['wall_ms']:.1f}x, relMSE {error:.4g}", flush=True)

    if a.comparisons_only:
        with open(os.path.join(a.out_dir, "results.json"), "w") as f:
            json.dump(results, f, indent=2)
        return 0
    print("growth", flush=True)
    light_counts = [1024, 4096] if q else [10000, 100000, 1000000]
    column_counts = [32, 128] if q else [256, 1024, 4096]
    row_counts = [16, 64] if q else [64, 256, 1024]
    cornell_brute = results["comparisons"][0]["brute"]["exr"]
    by_lights, by_columns, by_rows = [], [], []
    for n in light_counts:
        run = render(a.binary, a.out_dir, f"growth-l{n}", "cornell-box.gltf",
                     f"--method mrcs {common} --camera 1 --lights {n} --rows {rows} --columns {columns}")
        by_lights.append({"lights": n, "vpl_count": run["method_stats"]["vpl_count"], **stage_times(run),
                          "peak_device_memory_bytes": run["peak_device_memory_bytes"]})
    for c in column_counts:
        run = render(a.binary, a.out_dir, f"growth-c{c}", "cornell-box.gltf",
                     f"--method mrcs {common} --camera 1 --lights {lights} --rows {rows} --columns {c}")
        by_columns.append({"columns": c, **stage_times(run), "rel_mse": rel_mse(a.binary, run["exr"], cornell_brute)})
    for r in row_counts:  # the same lights as the brute-force render: its error is measured too
        run = render(a.binary, a.out_dir, f"growth-r{r}", "cornell-box.gltf",
                     f"--method mrcs {common} --camera 1 --lights {lights} --rows {r} --columns {columns}")
        by_rows.append({"rows": r, **stage_times(run), "rel_mse": rel_mse(a.binary, run["exr"], cornell_brute)})
    results["growth"] = {"by_lights": by_lights, "by_columns": by_columns, "by_rows": by_rows}
    with open(os.path.join(a.out_dir, "results.json"), "w") as f:
        json.dump(results, f, indent=2)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, series, key, title in [(axes[0], by_lights, "lights", f"{rows} rows, {columns} columns"),
                                   (axes[1], by_columns, "columns", f"{lights} lights, {rows} rows")]:
        x = [s[key] for s in series]
        for stage in ["lights", "rows", "clustering", "columns", "near_field"]:
            ax.plot(x, [max(s[stage + "_ms"], 1e-3) for s in series], marker="o", label=stage.replace("_", " "))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(key)
        ax.set_ylabel("ms (GPU; clustering: host)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle(f"row-column sampling on lavapipe, Cornell box camera 1, {size}x{size}")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(a.out_dir, "growth." + ext))
    return 0


if __name__ == "__main__":
    sys.exit(main())
