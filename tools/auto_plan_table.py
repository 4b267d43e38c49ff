#!/usr/bin/python3
"""The automatic plan against every method, on every bundled scene, each against a trusted reference.

    tools/auto_plan_table.py BUILD/manylight OUT_DIR [--quick] [--scenes a,b] [--size WxH]
                             [--reference-time SECONDS] [--merge] [--keep-references]

Per scene: `manylight reference` (the path tracer or compensated VPLs, whichever converges faster
there; its own estimated relMSE recorded), then `--method auto` (the pilot, the candidates it checked and
the error it predicted for the one it picked, then that render), then each method at its defaults (pt,
vpl, vpl --compensate, vsl, mrcs: one render each), and each again with `--time T`, T the automatic
render's wall time, pilot included (renders of its own seeds averaged until T: equal time). Each row:
wall time (from the render's stats), relMSE and per-channel mean ratio against the reference (`manylight
compare`). A row whose error is not at least 10x the reference's own estimate is marked: the reference
cannot tell it apart from its own noise. Writes OUT_DIR/results.json and OUT_DIR/results.md (the table
docs/measurements.md shows; with --merge, every scene measured so far); the renders go to OUT_DIR/renders
(not kept in the repository). --quick: small settings (a check that the tool works, not a measurement).
"""
import argparse
import json
import os
import re
import subprocess

from manylight_runs import ROOT, compare, run_render, write_results

SCENES = ["cornell-box", "closed-box", "colored-corner", "corner-light", "concert-hall", "kitchen",
          "anisotropic-tableau"]
METHODS = [("pt", "--method pt"), ("vpl", "--method vpl"), ("vpl --compensate", "--method vpl --compensate"),
           ("vsl", "--method vsl"), ("mrcs", "--method mrcs")]
TRUSTED = 10  # a reference must be this many times below the error it measures


def render(binary, out_dir, name, scene, args, size):
    exr = os.path.join(out_dir, "renders", name + ".exr")
    s = run_render(binary, scene + ".gltf", exr, exr[:-4] + ".json", args + " --width %d --height %d" % size,
                   png=False)
    row = {"exr": exr, "args": args, "wall_ms": s["wall_ms"], "method": s["settings"]["method"],
           "spp": s["samples_per_pixel"], "iterations": s["method_stats"].get("progressive", {}).get("iterations", 1)}
    if "auto" in s["settings"]:
        row["plan"] = s["settings"]["auto"]["plan"]
        table = s["method_stats"].get("auto_candidates")
        if table:
            chosen = [c for c in table["candidates"] if c["chosen"]][0]
            row["predicted_rel_mse"] = chosen["predicted_rel_mse"]
            row["candidates"] = table["candidates"]
    return row


def reference(binary, out_dir, scene, size, seconds):
    exr = os.path.join(out_dir, "renders", scene + "-reference.exr")
    command = [binary, "reference", os.path.join(ROOT, "scenes", scene + ".gltf"), "-o", exr, "--time", str(seconds),
               "--width", str(size[0]), "--height", str(size[1])]
    print("  " + " ".join(command[1:]), flush=True)
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
    estimate = re.search(r"estimated relMSE ([0-9.eE+-]+)", out)
    return {"exr": exr, "summary": out.replace("reference: ", ""),
            "estimated_rel_mse": float(estimate.group(1)) if estimate else None}


def measure(binary, row, ref):
    c = compare(binary, row["exr"], ref["exr"])
    row["rel_mse"], row["mean_ratio"] = c["rel_mse"], c["mean_ratio"]
    return row


def measure_scene(binary, out_dir, scene, size, reference_time, kept_reference=None):
    ref = kept_reference or reference(binary, out_dir, scene, size, reference_time)
    auto = measure(binary, render(binary, out_dir, scene + "-auto", scene, "--method auto", size), ref)
    seconds = auto["wall_ms"] / 1000
    rows = {}
    for key, args in METHODS:
        slug = key.replace(" --", "-")
        rows[key] = measure(binary, render(binary, out_dir, scene + "-" + slug, scene, args, size), ref)
        rows[key + " @T"] = measure(binary, render(binary, out_dir, scene + "-" + slug + "-equal", scene,
                                                   args + " --time %.2f" % seconds, size), ref)
    return {"reference": ref, "auto": auto, "methods": rows}


def cells(row, ref):
    """time, relMSE (marked where the reference cannot tell it from its noise), mean ratio r/g/b."""
    if row is None:
        return ["—"] * 3
    ratio = " / ".join("%.3f" % m if m is not None else "-" for m in row["mean_ratio"])
    trusted = ref["estimated_rel_mse"] is None or row["rel_mse"] >= TRUSTED * ref["estimated_rel_mse"]
    return ["%.1f s" % (row["wall_ms"] / 1000), "%.4f%s" % (row["rel_mse"], "" if trusted else " †"), ratio]


def table(results):
    lines = ["| scene | method | time | relMSE | mean ratio | at auto's time: time | relMSE | mean ratio |",
             "|---|---|---|---|---|---|---|---|"]
    for scene in SCENES:
        r = results["scenes"].get(scene)
        if not r:
            continue
        ref, auto = r["reference"], r["auto"]
        predicted = auto.get("predicted_rel_mse")
        pick = "**auto**: `%s`, predicted relMSE %s" % (
            auto.get("plan", ""), "%.4f" % predicted if predicted is not None else "— (not checked)")
        lines.append("| %s | %s | %s | | | |" % (scene, pick, " | ".join(cells(auto, ref))))
        for key, _ in METHODS:
            lines.append("| | %s | %s | %s |" % (key, " | ".join(cells(r["methods"].get(key), ref)),
                                                 " | ".join(cells(r["methods"].get(key + " @T"), ref))))
        lines.append("| | reference: %s | | | | | | |" % ref["summary"])
    lines += ["", "Each method at its defaults (one render), and with `--time` the automatic render's wall time "
              "(renders of their own seeds averaged). † the error is not %dx the reference's own estimated "
              "relMSE: the reference cannot tell it from its noise." % TRUSTED]
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--scenes", default=",".join(SCENES))
    parser.add_argument("--size", default="64x48")
    parser.add_argument("--reference-time", type=float, default=120)
    parser.add_argument("--merge", action="store_true",
                        help="keep the other scenes of OUT_DIR/results.json (rerun some scenes only)")
    parser.add_argument("--keep-references", action="store_true",
                        help="measure against the references OUT_DIR/results.json names, where their EXR is there "
                             "and of this size and time (a reference depends on the scene, not on the plan)")
    a = parser.parse_args()
    os.makedirs(os.path.join(a.out_dir, "renders"), exist_ok=True)
    size = (24, 18) if a.quick else tuple(int(v) for v in a.size.split("x"))
    seconds = 10 if a.quick else a.reference_time
    results = {"size": size, "reference_time_s": seconds, "scenes": {}}
    path = os.path.join(a.out_dir, "results.json")
    earlier = {}
    if os.path.exists(path):
        with open(path) as f:
            earlier = json.load(f)
    if a.merge:
        results["scenes"] = earlier.get("scenes", {})
    same_references = tuple(earlier.get("size", ())) == size and earlier.get("reference_time_s") == seconds
    for scene in a.scenes.split(","):
        print(scene, flush=True)
        kept = earlier.get("scenes", {}).get(scene, {}).get("reference") if a.keep_references and same_references else None
        if kept and not os.path.exists(kept["exr"]):
            kept = None
        results["scenes"][scene] = measure_scene(a.binary, a.out_dir, scene, size, seconds, kept)
        with open(path, "w") as f:  # what is done so far
            json.dump(results, f, indent=1)
    write_results(a.out_dir, results, table(results))


if __name__ == "__main__":
    main()
