#!/usr/bin/python3
"""The automatic plan's predicted error of its pick against the error that render turns out to have.

    tools/auto_prediction_check.py BUILD/manylight OUT_DIR [--size WxH] [--seeds N] [--scenes a,b]

Per bundled scene (the closed box left out: its camera sees no light): a reference from the unbiased
estimator that converges there (the path tracer, or compensated VPLs with shadow rays where a light
sits in a corner), its own estimated relMSE from its iterations' halves; then `--method auto --lights
256 --pilot-lights 256 --seed S` for S = 1..N, each render's relMSE against the reference beside the
relMSE its plan predicted for it (the stats' method_stats.auto_candidates). The ratio of the mean
measured error (the reference's own estimate subtracted) to the mean predicted one is what the issue
asks to be within 2x. Writes OUT_DIR/results.json and OUT_DIR/results.md.
"""
import argparse
import os

from manylight_runs import compare, run_render, write_results

POINTS = "--method vpl --lights 1024 --compensate --visibility ray --seed 77 --iterations 96"
PATHS = "--method pt --spp 256 --seed 77 --iterations 32"
SCENES = [("cornell-box", PATHS), ("colored-corner", POINTS), ("corner-light", POINTS), ("concert-hall", POINTS),
          ("kitchen", PATHS), ("anisotropic-tableau", PATHS)]


def chosen_candidate(stats):
    table = stats["method_stats"].get("auto_candidates")
    if not table:
        return None
    return [c for c in table["candidates"] if c["chosen"]][0]


def check_scene(binary, out_dir, scene, reference_args, size, seeds):
    sized = " --width %d --height %d" % size
    ref_exr = os.path.join(out_dir, "renders", scene + "-reference.exr")
    ref = run_render(binary, scene + ".gltf", ref_exr, ref_exr[:-4] + ".json", reference_args + sized, png=False)
    reference_error = ref["method_stats"]["progressive"]["estimated_rel_mse"]
    runs = []
    for seed in range(1, seeds + 1):
        exr = os.path.join(out_dir, "renders", "%s-auto-%d.exr" % (scene, seed))
        stats = run_render(binary, scene + ".gltf", exr, exr[:-4] + ".json",
                           "--method auto --lights 256 --pilot-lights 256 --seed %d" % seed + sized, png=False)
        chosen = chosen_candidate(stats)
        runs.append({"seed": seed, "pick": chosen["name"] if chosen else stats["settings"]["method"],
                     "predicted_rel_mse": chosen["predicted_rel_mse"] if chosen else None,
                     "rel_mse": compare(binary, exr, ref_exr)["rel_mse"]})
    predicted = [r["predicted_rel_mse"] for r in runs if r["predicted_rel_mse"] is not None]
    measured = sum(r["rel_mse"] for r in runs) / len(runs)
    ratio = (measured - reference_error) / (sum(predicted) / len(predicted)) if len(predicted) == len(runs) else None
    return {"reference_args": reference_args, "reference_estimated_rel_mse": reference_error, "runs": runs,
            "mean_rel_mse": measured, "ratio": ratio}


def table(results):
    lines = ["| scene | seed: pick, predicted / measured relMSE | measured over predicted (means) | reference's own relMSE |",
             "|---|---|---|---|"]
    for scene, r in results["scenes"].items():
        runs = "; ".join("%d: `%s` %s / %.4f" % (x["seed"], x["pick"], "—" if x["predicted_rel_mse"] is None
                                                  else "%.4f" % x["predicted_rel_mse"], x["rel_mse"]) for x in r["runs"])
        ratio = "—" if r["ratio"] is None else "%.2f" % r["ratio"]
        lines.append("| %s | %s | %s | %.2g |" % (scene, runs, ratio, r["reference_estimated_rel_mse"]))
    lines += ["", "%dx%d, 256 lights; the measured mean less the reference's own estimated relMSE, over the "
              "predicted mean." % tuple(results["size"])]
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("out_dir")
    parser.add_argument("--size", default="24x18")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--scenes", default=",".join(s for s, _ in SCENES))
    a = parser.parse_args()
    os.makedirs(os.path.join(a.out_dir, "renders"), exist_ok=True)
    size = tuple(int(v) for v in a.size.split("x"))
    references = dict(SCENES)
    results = {"size": size, "seeds": a.seeds, "scenes": {}}
    for scene in a.scenes.split(","):
        print(scene, flush=True)
        results["scenes"][scene] = check_scene(a.binary, a.out_dir, scene, references[scene], size, a.seeds)
    write_results(a.out_dir, results, table(results))


if __name__ == "__main__":
    main()
