#!/usr/bin/env python3
"""What the scheduler costs, and what merged parts are worth: one frame split over a one-node Slurm
cluster (tools/slurm/local-cluster.sh, started and stopped here; needs root, slurm-wlm and munge)
against the same renders run directly, and the merged frame's error against a reference next to one
seed's and one render of all the samples.

    tools/slurm/farm_measurement.py BINARY OUT   (writes OUT/results.json, OUT/results.md, the renders' stats)
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENE = os.path.join(ROOT, "scenes", "cornell-box.gltf")
WIDTH, HEIGHT, SEEDS, TILES, SPP = 128, 128, 4, "2x2", 64
RENDER = ["--method", "pt", "--spp", str(SPP)]
REFERENCE_SPP = 4096


def run(args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, **kw).stdout


def render(binary, out, *extra):
    run([binary, "render", SCENE, "--width", str(WIDTH), "--height", str(HEIGHT), *extra, "-o", out])


def compare(binary, a, reference):
    return json.loads(run([binary, "compare", a, reference, "--json"]))


def job_states(job):
    text = subprocess.run(["scontrol", "show", "job", job, "-o"], capture_output=True, text=True).stdout
    return [w.split("=")[1] for w in text.split() if w.startswith("JobState=")]


def wait_for(job, limit):
    end = time.time() + limit
    while time.time() < end:
        if not any(s in ("PENDING", "RUNNING", "CONFIGURING", "COMPLETING") for s in job_states(job)):
            return job_states(job)
        time.sleep(0.05)
    sys.exit(f"job {job} did not finish in {limit} s")


def cluster_frame(binary, work):
    """Submit to merged frame on the disk, timed; the job folder."""
    job = os.path.join(work, "job")
    start = time.time()
    ids = run([os.path.join(HERE, "submit.sh"), "--job-dir", job, "--scene", SCENE, "--output", os.path.join(job, "frame.exr"),
               "--width", str(WIDTH), "--height", str(HEIGHT), "--seeds", str(SEEDS), "--tiles", TILES, "--manylight", binary,
               "--sbatch", "--cpus-per-task=1", "--", *RENDER])
    jobs = dict(line.split()[0].split("=") for line in ids.splitlines())
    tasks_done = wait_for(jobs["render_job"], 600)
    tasks_seconds = time.time() - start
    merge_done = wait_for(jobs["merge_job"], 120)
    if set(tasks_done) != {"COMPLETED"} or merge_done != ["COMPLETED"]:
        sys.exit(f"the job failed: tasks {tasks_done}, merge {merge_done}")
    return job, tasks_seconds, time.time() - start


def direct_frame(binary, job, work):
    """The same tasks run directly, two at a time (the node's two task slots), and their merge, timed."""
    parts = []
    start = time.time()
    with open(os.path.join(job, "manifest.tsv")) as f:
        tasks = [line.rstrip("\n").split("\t") for line in f]
    running = []
    for index, seed, crop, _ in tasks:
        part = os.path.join(work, f"direct-{index}.exr")
        parts.append(part)
        running.append(subprocess.Popen([binary, "render", SCENE, "--width", str(WIDTH), "--height", str(HEIGHT), "--seed", seed,
                                         "--crop", crop, *RENDER, "-o", part], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        if len(running) == 2:
            for p in running:
                if p.wait() != 0:
                    sys.exit("a direct render failed")
            running = []
    for p in running:
        if p.wait() != 0:
            sys.exit("a direct render failed")
    run([binary, "merge", *parts, "-o", os.path.join(work, "direct.exr")])
    return time.time() - start


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    binary, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="manylight-farm-")
    cluster = os.path.join(work, "cluster")
    try:
        conf = run([os.path.join(HERE, "local-cluster.sh"), "start", cluster]).strip().split("=", 1)[1]
        os.environ["SLURM_CONF"] = conf
        job, tasks_seconds, cluster_seconds = cluster_frame(binary, work)
        direct_seconds = direct_frame(binary, job, work)
        reference = os.path.join(work, "reference.exr")
        render(binary, reference, "--method", "pt", "--spp", str(REFERENCE_SPP), "--seed", "1000", "--stats",
               os.path.join(out, "reference.json"))
        one_seed = os.path.join(work, "seed-1.exr")
        render(binary, one_seed, *RENDER, "--seed", "1", "--stats", os.path.join(out, "seed-1.json"))
        all_samples = os.path.join(work, "all-samples.exr")
        render(binary, all_samples, "--method", "pt", "--spp", str(SPP * SEEDS), "--seed", "1", "--stats",
               os.path.join(out, "all-samples.json"))
        errors = {name: compare(binary, path, reference)
                  for name, path in [("merged", os.path.join(job, "frame.exr")), ("one_seed", one_seed), ("all_samples", all_samples)]}
        identical = compare(binary, os.path.join(job, "frame.exr"), os.path.join(work, "direct.exr"))["rmse"] == 0
    finally:
        subprocess.run([os.path.join(HERE, "local-cluster.sh"), "stop", cluster])
        shutil.rmtree(work, ignore_errors=True)

    tasks = SEEDS * eval(TILES.replace("x", "*"))
    results = {"scene": "cornell-box.gltf", "size": [WIDTH, HEIGHT], "seeds": SEEDS, "tiles": TILES, "tasks": tasks,
               "render": RENDER, "reference_spp": REFERENCE_SPP, "cluster_seconds": cluster_seconds,
               "cluster_tasks_seconds": tasks_seconds, "direct_seconds": direct_seconds,
               "cluster_frame_equals_direct": identical,
               "rel_mse": {k: v["rel_mse"] for k, v in errors.items()},
               "mean_ratio": {k: v["mean_ratio"] for k, v in errors.items()}}
    with open(os.path.join(out, "reference.json")) as f:
        stats = json.load(f)  # the build and device every render of this run shares
    results.update(build=stats["build"], device=stats["device"])
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=2)
    e = results["rel_mse"]
    rows = [f"{WIDTH}×{HEIGHT}, `{' '.join(RENDER)}` a task, {SEEDS} seeds × {TILES} tiles = {tasks} tasks on the one-node "
            f"cluster (2 task slots), against the same tasks run directly two at a time.", "",
            "| path | wall, submit to merged frame | of which the tasks |", "|---|---:|---:|",
            f"| Slurm (job array + afterok merge) | {cluster_seconds:.1f} s | {tasks_seconds:.1f} s |",
            f"| directly | {direct_seconds:.1f} s | |",
            f"| ratio | {cluster_seconds / direct_seconds:.2f}× | |", "",
            f"The two frames are {'identical' if identical else 'NOT identical'} pixel for pixel.", "",
            f"| image | samples a pixel | relMSE against {REFERENCE_SPP} spp | mean ratio (r, g, b) |", "|---|---:|---:|---|",
            f"| one seed | {SPP} | {e['one_seed']:.3g} | {', '.join(f'{x:.4f}' for x in results['mean_ratio']['one_seed'])} |",
            f"| the merged frame ({SEEDS} seeds) | {SPP * SEEDS} | {e['merged']:.3g} | {', '.join(f'{x:.4f}' for x in results['mean_ratio']['merged'])} |",
            f"| one render of all the samples | {SPP * SEEDS} | {e['all_samples']:.3g} | {', '.join(f'{x:.4f}' for x in results['mean_ratio']['all_samples'])} |",
            "", f"Merged over one seed: {e['merged'] / e['one_seed']:.3f} (1/{SEEDS} = {1 / SEEDS:.3f} expected for independent seeds); "
            f"merged over one render of all the samples: {e['merged'] / e['all_samples']:.2f}."]
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write("\n".join(rows) + "\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
