"""What the measuring tools share: run `manylight render` with stats, `manylight compare` against a
reference, and write a tool's results.json and results.md (the table docs/measurements.md shows)."""
import json
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_render(binary, scene, exr, stats, args, png=True):
    """Renders scenes/<scene> to `exr` (and its PNG beside it) with --stats `stats`; returns the stats."""
    command = [binary, "render", os.path.join(ROOT, "scenes", scene), "-o", exr, "--stats", stats] + args.split()
    if png:
        command[5:5] = ["--png", exr[:-4] + ".png"]  # after "-o OUT.exr"
    print("  " + " ".join(command[1:]), flush=True)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(stats) as f:
        return json.load(f)


def compare(binary, image, reference):
    """`manylight compare IMAGE REFERENCE --json`: rel_mse, mean_ratio, ..."""
    out = subprocess.run([binary, "compare", image, reference, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def write_results(out_dir, results, table):
    with open(os.path.join(out_dir, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    with open(os.path.join(out_dir, "results.md"), "w") as f:
        f.write("\n".join(table) + "\n")
    print("\n".join(table))
