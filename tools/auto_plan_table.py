#!/usr/bin/python3
"""The automatic plan against the fixed methods on every bundled scene.

    tools/auto_plan_table.py BUILD/manylight OUT_DIR [--quick] [--scenes a,b] [--reference-spp N]
                             [--reference-time SECONDS] [--merge]

Per scene: `--method auto` (the pilot and the plan it prints, then the method it chose), the fixed
methods at two light counts (clamped VPLs, compensated VPLs, spherical lights), the path tracer at the
automatic render's time, and a path-traced reference. Each render's wall time comes from its own stats
(--stats: the automatic render's includes its pilot), its error (relMSE) from `manylight compare`
against the reference. "Best fixed at equal time" is the lowest error among the fixed renders that took
at most EQUAL_TIME_SLACK times the automatic render's time. Writes OUT_DIR/results.json and
OUT_DIR/results.md (the table docs/measurements.md shows, every scene measured so far with --merge); the renders and their stats go to OUT_DIR/renders (not kept in
the repository). --quick: small settings (a check that the tool works, not a measurement).
"""
import argparse
import json
import os
import subprocess

from manylight_runs import ROOT, compare, run_render, write_results
SCENES = ["cornell-box", "closed-box", "colored-corner", "corner-light", "concert-hall", "kitchen",
          "anisotropic-tableau"]
EQUAL_TIME_SLACK = 1.25


def fixed_methods(light_counts):
    runs = []
    for n in light_counts:
        runs += [("vpl-%d" % n, "VPLs clamped, %d" % n, "--method vpl --lights %d" % n),
                 ("vpl-comp-%d" % n, "VPLs compensated, %d" % n, "--method vpl --compensate --lights %d" % n),
                 ("vsl-%d" % n, "VSLs, %d" % n, "--method vsl --lights %d" % n)]
    return runs


def render(binary, out_dir, name, scene, args, size):
    exr = os.path.join(out_dir, "renders", name + ".exr")
    s = run_render(binary, scene + ".gltf", exr, exr[:-4] + ".json",
                   args + " --width %d --height %d" % size, png=False)
    return {"exr": exr, "args": args, "wall_ms": s["wall_ms"], "method": s["settings"]["method"],
            "plan": s["settings"].get("auto", {}).get("plan"), "decisions": s["method_stats"].get("auto_plan"),
            "spp": s["samples_per_pixel"]}


def rel_mse(binary, image, reference):
    return compare(binary, image, reference)["rel_mse"]


def path_tracer_at(binary, out_dir, scene, size, seconds):
    """The path tracer with the sample count that takes about `seconds` (timed from a 16-spp render)."""
    probe = render(binary, out_dir, scene + "-pt-probe", scene, "--method pt --spp 16", size)
    spp = max(1, int(round(16 * seconds * 1000 / probe["wall_ms"])))
    return render(binary, out_dir, scene + "-pt-equal", scene, "--method pt --spp %d" % spp, size)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--scenes", default=",".join(SCENES))
    parser.add_argument("--reference-spp", type=int, help="the reference's samples (default 1024, --quick 16)")
    parser.add_argument("--reference-time", type=float,
                        help="instead: `manylight reference` for this many seconds (its estimated error recorded)")
    parser.add_argument("--merge", action="store_true",
                        help="keep the other scenes of OUT_DIR/results.json (rerun some scenes only)")
    a = parser.parse_args()
    os.makedirs(os.path.join(a.out_dir, "renders"), exist_ok=True)
    size, lights, spp = ((24, 18), [128, 256], 16) if a.quick else ((64, 48), [1024, 4096], 1024)
    results = {"size": size, "light_counts": lights, "equal_time_slack": EQUAL_TIME_SLACK, "scenes": {}}
    path = os.path.join(a.out_dir, "results.json")
    if a.merge and os.path.exists(path):
        with open(path) as f:
            results["scenes"] = json.load(f)["scenes"]
    for scene in a.scenes.split(","):
        print(scene, flush=True)
        results["scenes"][scene] = measure_scene(a.binary, a.out_dir, scene, size, lights, a.reference_spp or spp,
                                                 a.reference_time)
        with open(path, "w") as f:  # what is done so far
            json.dump(results, f, indent=1)
    table = ["| scene | plan | auto: time, relMSE | best fixed at <= %.2fx its time | path tracer at its time |"
             " fixed methods (time, relMSE) | reference |" % EQUAL_TIME_SLACK, "|---|---|---|---|---|---|---|"]
    for scene in SCENES:
        if scene in results["scenes"]:
            table.append(table_row(scene, results["scenes"][scene]))
    write_results(a.out_dir, results, table)


def trusted_reference(binary, out_dir, scene, size, seconds):
    """`manylight reference`: the path tracer or compensated VPLs, whichever converges faster there."""
    exr = os.path.join(out_dir, "renders", scene + "-reference.exr")
    command = [binary, "reference", os.path.join(ROOT, "scenes", scene + ".gltf"), "-o", exr, "--time", str(seconds),
               "--width", str(size[0]), "--height", str(size[1])]
    print("  " + " ".join(command[1:]), flush=True)
    out = subprocess.run(command, check=True, capture_output=True, text=True).stdout.strip()
    return {"exr": exr, "args": "reference --time %g" % seconds, "summary": out, "spp": 0, "wall_ms": seconds * 1000}


def measure_scene(binary, out_dir, scene, size, lights, reference_spp, reference_time=None):
    if reference_time:
        reference = trusted_reference(binary, out_dir, scene, size, reference_time)
    else:
        reference = render(binary, out_dir, scene + "-reference", scene, "--method pt --spp %d" % reference_spp, size)
    auto = render(binary, out_dir, scene + "-auto", scene, "--method auto --lights %d" % lights[-1], size)
    auto["rel_mse"] = rel_mse(binary, auto["exr"], reference["exr"])
    fixed = {}
    for key, title, args in fixed_methods(lights):
        run = render(binary, out_dir, scene + "-" + key, scene, args, size)
        run["title"] = title
        run["rel_mse"] = rel_mse(binary, run["exr"], reference["exr"])
        fixed[key] = run
    pt = path_tracer_at(binary, out_dir, scene, size, auto["wall_ms"] / 1000)
    pt["title"] = "path tracer, %d spp" % pt["spp"]
    pt["rel_mse"] = rel_mse(binary, pt["exr"], reference["exr"])
    fixed["pt-equal"] = pt
    in_time = [r for r in fixed.values() if r["wall_ms"] <= EQUAL_TIME_SLACK * auto["wall_ms"]]
    best = min(in_time, key=lambda r: r["rel_mse"]) if in_time else None
    return {"reference": reference, "auto": auto, "fixed": fixed, "best_fixed_at_equal_time": best}


def table_row(scene, r):
    auto, best, pt = r["auto"], r["best_fixed_at_equal_time"], r["fixed"]["pt-equal"]
    others = "; ".join("%s %.1f s %.4f" % (f["title"], f["wall_ms"] / 1000, f["rel_mse"])
                       for key, f in r["fixed"].items() if key != "pt-equal")
    ref = r["reference"]
    ref_text = ref["summary"].replace("reference: ", "") if "summary" in ref else "path tracer, %d spp" % ref["spp"]
    return "| %s | `%s` | %.1f s, %.4f | %s | %.1f s, %.4f | %s | %s |" % (
        scene, auto["plan"], auto["wall_ms"] / 1000, auto["rel_mse"],
        "%s: %.1f s, %.4f" % (best["title"], best["wall_ms"] / 1000, best["rel_mse"]) if best else "none",
        pt["wall_ms"] / 1000, pt["rel_mse"], others, ref_text)


if __name__ == "__main__":
    main()
