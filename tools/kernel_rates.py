#!/usr/bin/env python3
"""Before and after, in one run: the kernels' rates for two builds of manylight on the same
machine, each command run by one build and then the other, so that a slower hour of a noisy machine
slows both. Writes OUT/kernel-rates.json and prints a markdown table.

    tools/kernel_rates.py BEFORE/manylight AFTER/manylight OUT [--scene-dir DIR]

Measured: raybench on the Cornell box and on a 200k-triangle heightfield (tools/make_dense_mesh.py),
the path tracer (Cornell box 256², 64 spp), instant radiosity (256², 4096 VPLs: primary hits, shadow
maps, gather), the shadow maps of 16384 VPLs at 32² (64², where the gather is small) and those of 4096
VPLs in the heightfield's room (a large scene). The FMA peak
and the traversal's share of it come from the after build's raybench (it measures them)."""
import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out.stdout


def raybench(binary, scene, repeat):
    """{kind: Mrays/s}, the FMA peak (GFLOP/s) and each kind's share of it, when the build reports them."""
    text = run([binary, "raybench", scene, "--repeat", str(repeat)])
    rates, shares, peak = {}, {}, None
    for line in text.splitlines():
        m = re.match(r"\s+(primary, closest hit|random segments, closest hit|random segments, any hit)\s+\d+ rays\s+"
                     r"[\d.]+ ms\s+([\d.]+) Mrays/s(?:.*?([\d.]+)% of the FMA peak)?", line)
        if m:
            rates[m.group(1)] = float(m.group(2))
            if m.group(3):
                shares[m.group(1)] = float(m.group(3))
        p = re.match(r"\s+FMA peak ([\d.]+) GFLOP/s", line)
        if p:
            peak = float(p.group(1))
    return rates, peak, shares


def render(binary, out_dir, tag, args, scene=os.path.join(ROOT, "scenes", "cornell-box.gltf")):
    """The stats of one render: {pass: GPU ms} and the stats JSON."""
    stats = os.path.join(out_dir, tag + ".json")
    run([binary, "render", scene, "-o", os.path.join(out_dir, tag + ".exr"),
         "--stats", stats] + args)
    with open(stats) as f:
        s = json.load(f)
    return {p["name"]: p["gpu_ms"] for p in s["passes"]}, s


def measurements(out_dir, dense):
    """The measurements, each a function (binary, tag) -> {result: value}, run by both builds in turn."""
    def rays(binary, tag):
        r = {}
        r["raybench_cornell"], peak, shares = raybench(binary, os.path.join(ROOT, "scenes", "cornell-box.gltf"), 16)
        r["raybench_dense"], _, dense_shares = raybench(binary, dense, 4)
        r["fma_peak_gflops"], r["fma_share_cornell"], r["fma_share_dense"] = peak, shares, dense_shares
        return r

    def path_tracer(binary, tag):
        passes, _ = render(binary, out_dir, tag + "-pt", ["--method", "pt", "--spp", "64", "--width", "256",
                                                          "--height", "256"])
        return {"pt_samples_per_s": 256 * 256 * 64 / (passes["trace_paths"] * 1e-3)}

    def instant_radiosity(binary, tag):
        passes, stats = render(binary, out_dir, tag + "-vpl", ["--method", "vpl", "--lights", "4096", "--width", "256",
                                                                "--height", "256"])
        lights = stats["counters"]["vpl"]["vpl_count"]
        return {"vpl_passes_ms": passes, "primary_samples_per_s": 256 * 256 / (passes["trace_primary"] * 1e-3),
                "gather_pairs_per_s": 256 * 256 * lights / (passes["gather_vpls"] * 1e-3),
                "shadow_map_texels_per_s": lights * 32 * 32 / (passes["render_shadow_maps"] * 1e-3)}

    def maps_16k(binary, tag):
        passes, stats = render(binary, out_dir, tag + "-maps16k", ["--method", "vpl", "--lights", "16384", "--width",
                                                                    "64", "--height", "64"])
        return {"shadow_maps_16k_ms": passes["render_shadow_maps"],
                "shadow_maps_16k_lights": stats["counters"]["vpl"]["vpl_count"]}

    def dense_maps(binary, tag):
        # A large scene, whose tiles' lists overflow into a ray per texel (render_shadow_maps.comp).
        passes, stats = render(binary, out_dir, tag + "-dense-maps", ["--method", "vpl", "--lights", "4096",
                                                                       "--width", "64", "--height", "64"], dense)
        return {"dense_shadow_map_texels_per_s": stats["counters"]["vpl"]["vpl_count"] * 32 * 32 / (
            passes["render_shadow_maps"] * 1e-3)}

    return [rays, path_tracer, instant_radiosity, maps_16k, dense_maps]


def table(before, after):
    rows = []
    def row(name, b, a, unit, fmt="{:.2f}"):
        rows.append(f"| {name} | {fmt.format(b)} {unit} | {fmt.format(a)} {unit} | {a / b:.2f}× |")
    for kind in ["primary, closest hit", "random segments, closest hit", "random segments, any hit"]:
        row(f"BVH, Cornell box, {kind}", before["raybench_cornell"][kind], after["raybench_cornell"][kind], "M rays/s")
    for kind in ["primary, closest hit", "random segments, closest hit", "random segments, any hit"]:
        row(f"BVH, 200k-triangle heightfield, {kind}", before["raybench_dense"][kind], after["raybench_dense"][kind],
            "M rays/s")
    row("`trace_paths`, Cornell box 256², 64 spp", before["pt_samples_per_s"] * 1e-3, after["pt_samples_per_s"] * 1e-3,
        "k samples/s", "{:.0f}")
    row("`trace_primary` (16 direct samples)", before["primary_samples_per_s"] * 1e-3,
        after["primary_samples_per_s"] * 1e-3, "k pixels/s", "{:.0f}")
    row("`render_shadow_maps` 32², 4096 VPLs", before["shadow_map_texels_per_s"] * 1e-6,
        after["shadow_map_texels_per_s"] * 1e-6, "M texels/s")
    row("`render_shadow_maps` 32², 16384 VPLs", before["shadow_maps_16k_ms"] * 1e-3, after["shadow_maps_16k_ms"] * 1e-3,
        "s", "{:.2f}")
    rows[-1] = rows[-1].rsplit("|", 2)[0] + f"| {before['shadow_maps_16k_ms'] / after['shadow_maps_16k_ms']:.2f}× faster |"
    row("`render_shadow_maps` 32², 4096 VPLs, 200k-triangle heightfield", before["dense_shadow_map_texels_per_s"] * 1e-6,
        after["dense_shadow_map_texels_per_s"] * 1e-6, "M texels/s")
    row("`gather_vpls`, 256², 4096 VPLs, shadow maps", before["gather_pairs_per_s"] * 1e-6,
        after["gather_pairs_per_s"] * 1e-6, "M pairs/s")
    return "| kernel | before | after | after / before |\n|---|---:|---:|---:|\n" + "\n".join(rows) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("out")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    dense = os.path.join(args.out, "dense200k.gltf")
    if not os.path.exists(dense):
        run([sys.executable, os.path.join(HERE, "make_dense_mesh.py"), dense, "--triangles", "200000"])
    before, after = {}, {}
    for measurement in measurements(args.out, dense):
        before.update(measurement(args.before, "before"))
        after.update(measurement(args.after, "after"))
    device = run([args.after, "devices"]).splitlines()[0]
    with open(os.path.join(args.out, "kernel-rates.json"), "w") as f:
        json.dump({"device": device, "builds": {"before": args.before, "after": args.after}, "before": before,
                   "after": after}, f, indent=1)
    print(table(before, after))
    peak = after["fma_peak_gflops"]
    if peak:
        print(f"FMA peak (after build's raybench): {peak:.1f} GFLOP/s; traversal's share of it: Cornell box "
              + ", ".join(f"{k} {v:.1f} %" for k, v in after["fma_share_cornell"].items()) + "; heightfield "
              + ", ".join(f"{k} {v:.1f} %" for k, v in after["fma_share_dense"].items()))


if __name__ == "__main__":
    main()
