#!/usr/bin/python3
"""Every measured table of docs/measurements.md: how each is measured and how its data become a table.

    tools/measurements.py run [NAME ...] [--binary build/manylight]   render the measurements' data
    tools/measurements.py page                                         write docs/measurements.md
    tools/measurements.py list                                         the measurements, by name

`run` executes a measurement's commands, which write their records (stats JSON, compare JSON, tools'
results.json, PNG previews) under docs/data/NAME/. `page` writes the whole of docs/measurements.md from
those records alone: every table names the build and the machine its records say they ran on and the
commands that made them. tools/make_docs.sh runs both for every measurement. A record that predates a
field says so ("not recorded"); nothing on the page is typed by hand.
"""
import argparse
import glob
import json
import os
import shlex
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "docs", "data")
PAGE = os.path.join(ROOT, "docs", "measurements.md")


def load(path):
    with open(path) as f:
        return json.load(f)


def exists(name, *parts):
    return os.path.exists(os.path.join(DATA, name, *parts))


def data(name, *parts):
    return os.path.join(DATA, name, *parts)


def fmt(x, digits=3):
    if x is None:
        return "—"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def seconds(ms):
    return "—" if ms is None else f"{ms / 1000:.2f} s"


def percent(share):
    return "—" if share is None else f"{100 * share:.2f} %"


def ratios(error):
    r = error.get("mean_ratio") if error else None
    return "—" if not r or None in r else ", ".join(f"{x:.3f}" for x in r)


def device_of(record):
    """The machine a record names: its device and driver, or what is missing."""
    d = record.get("device") if isinstance(record, dict) else None
    if isinstance(d, dict):
        return f"{d.get('name', '?')}, {d.get('driver_name', '?')} {d.get('driver_info', '')}".strip()
    if isinstance(d, str):
        return d
    return "not recorded"


def build_of(record):
    b = record.get("build") if isinstance(record, dict) else None
    return b.get("commit", "not recorded") if isinstance(b, dict) else "not recorded"


def provenance(records, commands, note=None):
    """The lines under a table: the builds and machines of its records, and the commands that made them."""
    builds = sorted({build_of(r) for r in records})
    devices = sorted({device_of(r) for r in records})
    lines = [f"Build: {', '.join(builds)}. Machine: {'; '.join(devices)}."]
    if note:
        lines.append(note)
    lines.append("Commands (`tools/measurements.py run` with build/manylight as `$m`):")
    lines.append("")
    lines.append("```sh")
    lines.extend(commands)
    lines.append("```")
    return lines


def passes_of(stats):
    return {p["name"]: p["gpu_ms"] for p in stats.get("passes", [])}


# ---- the measurements -------------------------------------------------------------------------------

SKY = "--environment-color 0.6,0.8,1.2"
DIM_SKY = "--environment-color 0.15,0.2,0.3"  # under a sun: the sky fills the shadows in


class Measurement:
    def __init__(self, name, title, commands, table, intro=""):
        self.name, self.title, self.commands, self.table, self.intro = name, title, commands, table, intro

    def shell(self):
        return [c.format(m="$m", d=f"docs/data/{self.name}", SKY=SKY, DIM_SKY=DIM_SKY) for c in self.commands]


def clamping_table(m):
    d = lambda f: data(m.name, f)
    names = [("corner-vpl-unclamped", "VPLs, no clamping"), ("corner-vpl-clamped", "VPLs, automatic clamp"),
             ("corner-vpl-compensated", "VPLs, automatic clamp, compensated"), ("corner-pt", "path tracer (reference)")]
    rows, records = ["| render | clamp c | energy clamping removed | compensation's share | mean / reference (r, g, b) | GPU | wall |",
                     "|---|---:|---:|---:|---|---:|---:|"], []
    for stem, label in names:
        if not os.path.exists(d(stem + ".json")):
            continue
        s = load(d(stem + ".json"))
        records.append(s)
        ms = s.get("method_stats", {})
        error = load(d(stem + "-error.json")) if os.path.exists(d(stem + "-error.json")) else None
        comp = ms.get("compensation", {}).get("energy_share")
        rows.append(f"| {label} | {fmt(ms.get('clamp'))} | {percent(ms.get('energy_removed_relative'))} | {percent(comp)} | "
                    f"{ratios(error) if stem != 'corner-pt' else '1'} | {seconds(s.get('gpu_ms_total'))} | {seconds(s.get('wall_ms'))} |")
    images = [f"![{label}](data/{m.name}/{stem}.png)" for stem, label in names if os.path.exists(d(stem + ".png"))]
    if os.path.exists(d("corner-vpl-compensated.compensation.png")):
        images.insert(3, f"![compensation term alone](data/{m.name}/corner-vpl-compensated.compensation.png)")
    return rows + [""] + [" ".join(images)], records


def ladder_table(m):
    rows = ["| VPLs (made) | trace_primary | generate_vpls | render_shadow_maps | gather_vpls | wall | relMSE | mean / reference (r, g, b) |",
            "|---|---:|---:|---:|---:|---:|---:|---|"]
    records = []
    for n in (1024, 4096, 16384):
        path = data(m.name, f"cornell-vpl-{n}.json")
        if not os.path.exists(path):
            continue
        s = load(path)
        records.append(s)
        error = load(data(m.name, f"cornell-vpl-{n}-error.json"))
        p = passes_of(s)
        made = s.get("method_stats", {}).get("vpl_count")
        rows.append(f"| {n} ({made}) | {seconds(p.get('trace_primary'))} | {seconds(p.get('generate_vpls'))} | "
                    f"{seconds(p.get('render_shadow_maps'))} | {seconds(p.get('gather_vpls'))} | {seconds(s['wall_ms'])} | "
                    f"{fmt(error['rel_mse'], 4)} | {ratios(error)} |")
    return rows, records


def visibility_table(m):
    rows = ["| shadow-map size | pairs whose visibility crosses 0.5 | mean abs(V_map − V_ray) | energy the maps move (of exact) |",
            "|---:|---:|---:|---:|"]
    records = []
    for size in (32, 128):
        path = data(m.name, f"visibility-{size}.json")
        if not os.path.exists(path):
            continue
        s = load(path)
        records.append(s)
        ms = s["method_stats"]
        rows.append(f"| {size}² | {percent(ms['visibility_mismatch_fraction'])} | {fmt(ms['visibility_mean_abs_difference'])} | "
                    f"{percent(ms.get('visibility_energy_moved_relative'))} |")
    return rows, records


def closed_box_table(m):
    rows = ["| visibility | 32² maps | 128² maps | 32², compensated | 128², compensated |", "|---|---:|---:|---:|---:|"]
    records = []
    for vis in ("shadow-map", "hybrid", "ray"):
        cells = []
        for comp in ("", "-compensated"):
            for size in (32, 128):
                path = data(m.name, f"closed-box-{vis}-{size}{comp}-error.json")
                stats = data(m.name, f"closed-box-{vis}-{size}{comp}.json")
                if os.path.exists(stats):
                    records.append(load(stats))
                cells.append(fmt(load(path)["rmse"]) if os.path.exists(path) else "—")
        rows.append(f"| `{vis}` | {cells[0]} | {cells[1]} | {cells[2]} | {cells[3]} |")
    return rows, records


def window_room_table(m):
    rows = ["| visibility | mean ratio to the path tracer (r, g, b) | relMSE | render_shadow_maps | gather_vpls | wall |",
            "|---|---|---:|---:|---:|---:|"]
    records = []
    reference = data(m.name, "window-room-pt.json")
    if os.path.exists(reference):
        records.append(load(reference))
    for vis in ("shadow-map", "hybrid", "ray"):
        path, error = data(m.name, f"window-room-{vis}.json"), data(m.name, f"window-room-{vis}-error.json")
        if not os.path.exists(path) or not os.path.exists(error):
            continue
        s, e = load(path), load(error)
        records.append(s)
        p = passes_of(s)
        rows.append(f"| `{vis}` | {ratios(e)} | {fmt(e.get('rel_mse'))} | {seconds(p.get('render_shadow_maps'))} | "
                    f"{seconds(p.get('gather_vpls'))} | {seconds(s['wall_ms'])} |")
    return rows, records


SKY_ROOM_RENDERS = [("sky-room-auto", "automatic plan"), ("sky-room-pt-equal", "path tracer, the plan's time"),
                    ("sky-room-vpl", "vpl"), ("sky-room-vpl-compensated", "vpl --compensate"), ("sky-room-vsl", "vsl"),
                    ("sky-room-mrcs", "mrcs")]


def sky_room_table(m):
    rows = ["| render | settings it ran | mean ratio to the reference (r, g, b) | relMSE | wall |", "|---|---|---|---:|---:|"]
    records = []
    reference = data(m.name, "sky-room-reference.json")
    if os.path.exists(reference):
        records.append(load(reference))
    for stem, label in SKY_ROOM_RENDERS:
        path, error = data(m.name, stem + ".json"), data(m.name, stem + "-error.json")
        if not os.path.exists(path) or not os.path.exists(error):
            continue
        s, e = load(path), load(error)
        records.append(s)
        ran = (s["settings"].get("auto") or {}).get("plan") or f"--method {s['settings']['method']} --spp {s['samples_per_pixel']}"
        rows.append(f"| {label} | `{ran}` | {ratios(e)} | {fmt(e.get('rel_mse'))} | "
                    f"{seconds(s['wall_ms'])} |")
    seeds = sorted(glob.glob(data(m.name, "sky-room-compensated-seed-*-error.json")))
    if seeds:
        per_seed = [load(path)["mean_ratio"] for path in seeds]
        mean = [sum(r[c] for r in per_seed) / len(per_seed) for c in range(3)]
        low = [min(r[c] for r in per_seed) for c in range(3)]
        high = [max(r[c] for r in per_seed) for c in range(3)]
        rows.append(f"| vpl --compensate, the mean of {len(seeds)} seeds' images | `--method vpl --compensate --seed 1..{len(seeds)}` | "
                    f"{', '.join(f'{x:.3f}' for x in mean)} (each seed's: {', '.join(f'{a:.3f}–{b:.3f}' for a, b in zip(low, high))}) | — | — |")
    images = [f"![{label}](data/{m.name}/{stem}.png)" for stem, label in [("sky-room-reference", "reference")] + SKY_ROOM_RENDERS
              if os.path.exists(data(m.name, stem + ".png"))]
    return rows + ["", "Reference, then the rows in order:", "", " ".join(images)], records


MATERIAL_SCENES = [("alpha-panel", "an alphaMode MASK panel's checker shadow"),
                   ("normal-wall", "a normal-mapped wall under a grazing sun"),
                   ("texcoord1", "a texture on TEXCOORD_1 through KHR_texture_transform"),
                   ("no-camera", "no camera, no light: framed, under a sky")]


GALLERY_RENDERS = (("auto", "automatic plan"), ("pt-equal", "path tracer, the plan's time"))


def gallery_table(scenes, renders=GALLERY_RENDERS):
    """A gallery's table: each scene's reference (pt, 2048 spp, seed 4242), then each render of `renders`
    ((file stem, label)) with its error against it."""
    def table(m):
        rows = ["| scene | render | settings it ran | mean ratio to the path tracer (r, g, b) | relMSE | wall |",
                "|---|---|---|---|---:|---:|"]
        records, images = [], []
        for scene, what in scenes:
            reference = data(m.name, scene + "-reference.json")
            if not os.path.exists(reference):
                continue
            ref = load(reference)
            records.append(ref)
            rows.append(f"| {scene}: {what} | path tracer, 2048 spp (the reference) | `--method pt --spp 2048 --seed 4242` | — | — | "
                        f"{seconds(ref['wall_ms'])} |")
            for render, label in renders:
                path, error = data(m.name, f"{scene}-{render}.json"), data(m.name, f"{scene}-{render}-error.json")
                if not os.path.exists(path) or not os.path.exists(error):
                    continue
                s, e = load(path), load(error)
                records.append(s)
                ran = (s["settings"].get("auto") or {}).get("plan") or (
                    f"--method {s['settings']['method']}" + (" --compensate" if s["settings"].get("compensate") else "") +
                    f" --spp {s['samples_per_pixel']}")
                rows.append(f"| | {label} | `{ran}` | {ratios(e)} | {fmt(e.get('rel_mse'))} | {seconds(s['wall_ms'])} |")
            images += [f"![{scene} {r}](data/{m.name}/{scene}-{r}.png)" for r in ["reference"] + [r for r, _ in renders]
                       if os.path.exists(data(m.name, f"{scene}-{r}.png"))]
        return rows + ["", "Each scene's reference, then its renders in the table's order:", "",
                       " ".join(images)], records
    return table


def visibility_cost_table(m):
    rows = ["| visibility | render_shadow_maps | gather_vpls | wall |", "|---|---:|---:|---:|"]
    records = []
    for vis in ("shadow-map", "hybrid", "ray"):
        path = data(m.name, f"visibility-cost-{vis}.json")
        if not os.path.exists(path):
            continue
        s = load(path)
        records.append(s)
        p = passes_of(s)
        rows.append(f"| `{vis}` | {seconds(p.get('render_shadow_maps'))} | {seconds(p.get('gather_vpls'))} | {seconds(s['wall_ms'])} |")
    return rows, records


def memory_table(m):
    rows = ["| `--lights` | VPLs made | light-set chunks | peak device memory |", "|---:|---:|---:|---:|"]
    records = []
    for n, stem in ((4096, "vpl-4k"), (262144, "vpl-256k")):
        path = data(m.name, stem + ".json")
        if not os.path.exists(path):
            continue
        s = load(path)
        records.append(s)
        ms = s["method_stats"]
        rows.append(f"| {n} | {ms.get('vpl_count')} | {ms.get('light_chunks', '—')} | {s['peak_device_memory_bytes'] / 2**20:.1f} MiB |")
    return rows, records


def nearest_row(rows, seconds_wanted):
    import math
    return min(rows, key=lambda r: abs(math.log(r["wall_ms"] / 1000 / seconds_wanted)))


def sweep_table(m):
    path = data(m.name, "results.json")
    if not os.path.exists(path):
        return ["(no data)"], []
    doc = load(path)
    curves = {}
    for r in doc["results"]:
        if r["curve"].endswith(" progressive"):
            curves.setdefault(r["curve"], []).append(r)
    rows = [f"Reference: `{os.path.relpath(doc['reference'], ROOT) if os.path.isabs(doc['reference']) else doc['reference']}`, "
            f"its own estimated relMSE {fmt(doc.get('reference_estimated_rel_mse'))}; {doc['width']}×{doc['height']}.", "",
            "| progressive curve | relMSE at ~1 s | ~5 s | ~20 s |", "|---|---:|---:|---:|"]
    for curve, rs in curves.items():
        cells = [fmt(nearest_row(rs, t)["rel_mse"], 2) for t in (1, 5, 20)]
        rows.append(f"| {curve} | {cells[0]} | {cells[1]} | {cells[2]} |")
    rows += ["", f"![error against time](data/{m.name}/sweep.png)", ""]
    if exists(m.name, "crossings.md"):
        with open(data(m.name, "crossings.md")) as f:
            rows += ["Where each progressive curve crosses the path tracer's (`tools/sweep_crossings.py`):", ""]
            rows += f.read().rstrip().splitlines()
    rows += ["", f"Every row: `data/{m.name}/results.csv`."]
    return rows, [doc]


def embedded_table(m, stem="results"):
    """A tool's own table (its results.md, written with its results.json)."""
    md, js = data(m.name, stem + ".md"), data(m.name, stem + ".json")
    if not os.path.exists(md):
        return ["(no data)"], []
    with open(md) as f:
        rows = f.read().rstrip().splitlines()
    records = [load(js)] if os.path.exists(js) else []
    # A tool's results.json keeps its renders' stats beside it: their machine and build.
    for stats in sorted(glob.glob(data(m.name, "**", "*.json"), recursive=True)):
        if os.path.basename(stats) != stem + ".json":
            try:
                s = load(stats)
            except ValueError:
                continue
            if isinstance(s, dict) and "device" in s:
                records.append(s)
    return rows, records


def row_column_table(m):
    rows, records = [], []
    for sub, title in (("256", "256², 100k lights, 256 rows, 1024 columns"), ("", "64², 100k lights"),
                       ("vsl-corner", "spherical lights, corner light, 64²"), ("vsl-kitchen", "spherical lights, kitchen, 64²"),
                       ("vsl-concert", "spherical lights, concert hall, 64²")):
        path = data(m.name, sub, "results.json") if sub else data(m.name, "results.json")
        if not os.path.exists(path):
            continue
        doc = load(path)
        rows += [f"**{title}**", "", "| scene | brute force | row-column sampling | faster | relMSE |", "|---|---:|---:|---:|---:|"]
        for c in doc.get("comparisons", []):
            rows.append(f"| {c['scene']} | {seconds(c['brute']['wall_ms'])} | {seconds(c['mrcs']['wall_ms'])} | "
                        f"{c['speedup_wall']:.1f}× | {fmt(c['rel_mse'])} |")
        rows.append("")
        growth = doc.get("growth", {})
        if growth.get("by_lights"):
            rows += ["Growth with the light count (256 rows, 1024 columns):", "",
                     "| lights | lights | rows | clustering (host) | columns | near field | wall | peak device memory |",
                     "|---:|---:|---:|---:|---:|---:|---:|---:|"]
            for g in growth["by_lights"]:
                rows.append(f"| {g['lights']} | {seconds(g['lights_ms'])} | {seconds(g['rows_ms'])} | {seconds(g['clustering_ms'])} | "
                            f"{seconds(g['columns_ms'])} | {seconds(g['near_field_ms'])} | {seconds(g['wall_ms'])} | "
                            f"{g['peak_device_memory_bytes'] / 2**20:.1f} MiB |")
            rows.append("")
        for key, what in (("by_columns", "columns"), ("by_rows", "rows")):
            if growth.get(key):
                rows += [f"With the {what} (at the brute-force render's light count):", "",
                         f"| {what} | rows | clustering (host) | columns | wall | relMSE |", "|---:|---:|---:|---:|---:|---:|"]
                for g in growth[key]:
                    rows.append(f"| {g[what]} | {seconds(g['rows_ms'])} | {seconds(g['clustering_ms'])} | {seconds(g['columns_ms'])} | "
                                f"{seconds(g['wall_ms'])} | {fmt(g['rel_mse'])} |")
                rows.append("")
        for stats in sorted(glob.glob(os.path.join(os.path.dirname(path), "*.json"))):
            s = load(stats)
            if isinstance(s, dict) and "device" in s:
                records.append(s)
    if exists(m.name, "growth.png"):
        rows.append(f"![growth](data/{m.name}/growth.png)")
    return rows, records


def bench_table(m, stem):
    path = data(m.name, stem + ".json")
    if not os.path.exists(path):
        return ["(no data)"], []
    doc = load(path)
    rows = [f"FMA peak {doc.get('fma_peak_gflops', 0):.1f} GFLOP/s; medians of {doc['repeat']} runs after {doc['warmup']} warm-up.", "",
            "| case | pass | median | min | max | rate | share of the FMA peak |", "|---|---|---:|---:|---:|---:|---:|"]
    for c in doc["cases"]:
        for p in c["passes"]:
            rate = ""
            if "per_second" in p:
                v = p["per_second"]
                rate = (f"{v * 1e-6:.2f} M" if v >= 1e6 else f"{v * 1e-3:.0f} k") + f" {p['work']['unit']}/s"
            share = percent(p["fma_share"]) if "fma_share" in p else ""
            rows.append(f"| {c['name']} | {p['name']} | {p['median_ms']:.1f} ms | {p['min_ms']:.1f} ms | {p['max_ms']:.1f} ms | {rate} | {share} |")
        w = c["wall_ms"]
        rows.append(f"| {c['name']} | **wall** | {w['median_ms']:.0f} ms | {w['min_ms']:.0f} ms | {w['max_ms']:.0f} ms | | |")
    return rows, [doc]


def specialised_table(m):
    path = data(m.name, "specialised-vs-general-lavapipe.json")
    if not os.path.exists(path):
        return ["(no data)"], []
    doc = load(path)
    cases = {c["name"]: c for c in doc["cases"]}
    a, b = cases.get("cornell-vpl-4k"), cases.get("cornell-vpl-4k-general")
    rows = ["| pass | specialised (triangle lights only) | general (every feature) | general / specialised |", "|---|---:|---:|---:|"]
    pa = {p["name"]: p["median_ms"] for p in a["passes"]}
    pb = {p["name"]: p["median_ms"] for p in b["passes"]}
    for name in pa:
        if name in pb:
            rows.append(f"| {name} | {pa[name]:.0f} ms | {pb[name]:.0f} ms | {pb[name] / pa[name]:.2f} |")
    rows.append(f"| wall | {a['wall_ms']['median_ms'] / 1000:.2f} s | {b['wall_ms']['median_ms'] / 1000:.2f} s | "
                f"{b['wall_ms']['median_ms'] / a['wall_ms']['median_ms']:.2f} |")
    return rows, [doc]


def sweep(name, scene, size, seconds_, runs, extra=""):
    w, h = size
    refs = [f"$m reference scenes/{scene} {extra}--width {w} --height {h} --time {seconds_} --seed {s} -o {{d}}/reference-{s}.exr"
            for s in range(1, runs + 1)]
    merge = ([f"$m merge {' '.join(f'{{d}}/reference-{s}.exr' for s in range(1, runs + 1))} -o {{d}}/reference.exr"]
             if runs > 1 else [f"mv {{d}}/reference-1.exr {{d}}/reference.exr"])
    return refs + merge + [
        f"$m sweep scenes/{scene} {extra}--out {{d}} --width {w} --height {h} --reference {{d}}/reference.exr "
        "--methods pt,vpl,vpl-compensated,vsl,mrcs --budget 3 --progressive 20",
        "/usr/bin/python3 tools/sweep_crossings.py {d}/results.json > {d}/crossings.md"]


CORNER = "scenes/corner-light.gltf"
MEASUREMENTS = [
    Measurement("clamping", "What clamping removes, and compensation adds back: the corner light", [
        f"$m render {CORNER} --method vpl --lights 4096 --visibility shadow-map --clamp off --width 192 --height 144 -o {{d}}/corner-vpl-unclamped.exr --png {{d}}/corner-vpl-unclamped.png --stats {{d}}/corner-vpl-unclamped.json",
        f"$m render {CORNER} --method vpl --lights 4096 --visibility shadow-map --width 192 --height 144 -o {{d}}/corner-vpl-clamped.exr --png {{d}}/corner-vpl-clamped.png --stats {{d}}/corner-vpl-clamped.json",
        f"$m render {CORNER} --method vpl --lights 4096 --visibility shadow-map --compensate --width 192 --height 144 -o {{d}}/corner-vpl-compensated.exr --png {{d}}/corner-vpl-compensated.png --stats {{d}}/corner-vpl-compensated.json",
        f"$m render {CORNER} --method pt --spp 2048 --width 192 --height 144 -o {{d}}/corner-pt.exr --png {{d}}/corner-pt.png --stats {{d}}/corner-pt.json",
        "for v in unclamped clamped compensated; do $m compare {d}/corner-vpl-$v.exr {d}/corner-pt.exr --json > {d}/corner-vpl-$v-error.json; done",
    ], clamping_table, "192×144, 4096 VPLs, one render each, against a 2048-spp path-traced reference; on this scene both "
       "are heavy-tailed (the light 3 cm from a corner), so a single render's mean is usually below its expectation."),
    Measurement("vpl-ladder", "Instant radiosity against the path tracer: the Cornell box", [
        "$m render scenes/cornell-box.gltf --method pt --spp 1024 --width 256 --height 256 -o {d}/cornell-pt.exr --stats {d}/cornell-pt.json",
        "for n in 1024 4096 16384; do $m render scenes/cornell-box.gltf --method vpl --lights $n --visibility shadow-map --width 256 --height 256 -o {d}/cornell-vpl-$n.exr --stats {d}/cornell-vpl-$n.json; "
        "$m compare {d}/cornell-vpl-$n.exr {d}/cornell-pt.exr --json > {d}/cornell-vpl-$n-error.json; done",
    ], ladder_table, "256², one primary hit a pixel, 16 direct samples, 32² shadow maps, the automatic clamp, against 1024 spp."),
    Measurement("visibility", "Shadow maps against shadow rays: the Cornell box", [
        "for s in 32 128; do $m render scenes/cornell-box.gltf --method vpl --lights 256 --width 64 --height 64 --visibility compare --shadow-map-size $s -o {d}/visibility-$s.exr --stats {d}/visibility-$s.json; done",
    ], visibility_table, "256 VPLs at 64², every (pixel, VPL) pair seen through its map and by a ray."),
    Measurement("closed-box", "A camera inside a closed box lit from outside: pixel RMSE against the exact 0", [
        "$m render scenes/closed-box.gltf --method pt --spp 1 --max-depth 1 --width 32 --height 32 -o {d}/closed-box-zero.exr",
        "for vis in shadow-map hybrid ray; do for size in 32 128; do for comp in '' --compensate; do n=closed-box-$vis-$size${{comp:+-compensated}}; "
        "$m render scenes/closed-box.gltf --method vpl --lights 1024 --width 32 --height 32 --visibility $vis --shadow-map-size $size $comp -o {d}/$n.exr --stats {d}/$n.json; "
        "$m compare {d}/$n.exr {d}/closed-box-zero.exr --json > {d}/$n-error.json; done; done; done",
    ], closed_box_table, "1024 VPLs at 32²; pixels outside the box are of order 1."),
    Measurement("window-room", "A room lit through a window: what each visibility lets through the walls", [
        "python3 tools/make_window_room.py {d}/window-room.gltf",
        "$m render {d}/window-room.gltf --method pt --spp 2048 --width 96 --height 72 -o {d}/window-room-pt.exr --stats {d}/window-room-pt.json",
        "for vis in shadow-map hybrid ray; do $m render {d}/window-room.gltf --method vpl --lights 4096 --compensate --visibility $vis "
        "--width 96 --height 72 -o {d}/window-room-$vis.exr --stats {d}/window-room-$vis.json; "
        "$m compare {d}/window-room-$vis.exr {d}/window-room-pt.exr --json > {d}/window-room-$vis-error.json; done",
    ], window_room_table,
        "`tools/make_window_room.py`: a closed room of single-sided walls with a window, a sun outside; 96×72, "
        "4096 compensated VPLs (unbiased but for visibility) against 2048-spp path tracing. Light the maps let "
        "through the walls shows as a mean above the path tracer's."),
    Measurement("sky-room", "A room lit by a sky and a sun through its window: every method, and the plan", [
        "python3 tools/make_window_room.py {d}/sky-room.gltf",
        "$m render {d}/sky-room.gltf {SKY} --method pt --spp 4096 --seed 4242 --width 96 --height 72 -o {d}/sky-room-reference.exr "
        "--png {d}/sky-room-reference.png --stats {d}/sky-room-reference.json",
        "$m render {d}/sky-room.gltf {SKY} --method auto --width 96 --height 72 -o {d}/sky-room-auto.exr --png {d}/sky-room-auto.png "
        "--stats {d}/sky-room-auto.json",
        "t=$(python3 -c \"import json; print(json.load(open('{d}/sky-room-auto.json'))['wall_ms'] / 1000)\"); "
        "$m render {d}/sky-room.gltf {SKY} --method pt --time $t --width 96 --height 72 -o {d}/sky-room-pt-equal.exr "
        "--png {d}/sky-room-pt-equal.png --stats {d}/sky-room-pt-equal.json",
        "for r in 'vpl' 'vpl-compensated --compensate' 'vsl' 'mrcs'; do set -- $r; n=sky-room-$1; method=${{1%-compensated}}; "
        "$m render {d}/sky-room.gltf {SKY} --method $method $2 --width 96 --height 72 -o {d}/$n.exr --png {d}/$n.png --stats {d}/$n.json; done",
        "for r in auto pt-equal vpl vpl-compensated vsl mrcs; do $m compare {d}/sky-room-$r.exr {d}/sky-room-reference.exr --json "
        "> {d}/sky-room-$r-error.json; done",
        "for seed in 1 2 3 4 5 6; do n={d}/sky-room-compensated-seed-$seed; $m render {d}/sky-room.gltf {SKY} --method vpl --compensate "
        "--seed $seed --width 96 --height 72 -o $n.exr --stats $n.json; $m compare $n.exr {d}/sky-room-reference.exr --json > $n-error.json; done",
    ], sky_room_table,
        "`tools/make_window_room.py` (the window room: single-sided walls, a 1.2 × 1 m window, a sun) under a blue "
        "sky, `--environment-color 0.6,0.8,1.2`; 96×72, each method at its defaults, against a 4096-spp path-traced "
        "reference of its own seed (a reference sharing the renders' seed shares their first samples, and "
        "hides their error). The sky's light paths start on the disk of the scene's bounding sphere, and about "
        "one in thirty passes the window: one light set's image mean is a few percent off either way (the "
        "many-light rows are one set each), and the mean of several seeds' images shows the estimator's."),
    Measurement("material-scenes", "Gallery: what users' files carry (alpha, normal maps, texture sets, no camera)", [
        "python3 tools/make_material_scenes.py {d}",
        "for s in alpha-panel normal-wall texcoord1 no-camera; do if [ $s = no-camera ]; then e='{SKY}'; else e='{DIM_SKY}'; fi; "
        "$m render {d}/$s.gltf $e --method pt --spp 2048 --seed 4242 --width 96 --height 72 -o {d}/$s-reference.exr "
        "--png {d}/$s-reference.png --stats {d}/$s-reference.json; "
        "$m render {d}/$s.gltf $e --method auto --width 96 --height 72 -o {d}/$s-auto.exr --png {d}/$s-auto.png "
        "--stats {d}/$s-auto.json; "
        "t=$(python3 -c \"import json; print(json.load(open('{d}/'+'$s'+'-auto.json'))['wall_ms'] / 1000)\"); "
        "$m render {d}/$s.gltf $e --method pt --time $t --width 96 --height 72 -o {d}/$s-pt-equal.exr "
        "--png {d}/$s-pt-equal.png --stats {d}/$s-pt-equal.json; "
        "for r in auto pt-equal; do $m compare {d}/$s-$r.exr {d}/$s-reference.exr --json > {d}/$s-$r-error.json; done; done",
    ], gallery_table(MATERIAL_SCENES),
        "`tools/make_material_scenes.py`: the scenes of the features most published glTF files use, rendered at "
        "96×72 by the path tracer (2048 spp, seed 4242: the reference), by the automatic plan at its defaults, and by the path "
        "tracer in the plan's time. Under a sun the sky is dim (`--environment-color 0.15,0.2,0.3`); the file "
        "without a camera or a light is framed and lit by the sky of the sky room. The plan rows were measured at "
        "3e07efb, where a directly lit scene's path tracer ran the preset's 64 spp; since 6c2bf87 it runs what its "
        "pilot fits in the budget (the alpha panel: 593 spp, relMSE 0.00084; docs/methods/auto.md)."),
    Measurement("glass", "Gallery: glass (a ball of index 1.5 and a thin pane, under an emissive panel)", [
        "python3 tools/make_material_scenes.py {d} glass",
        "$m render {d}/glass.gltf --method pt --spp 2048 --seed 4242 --width 96 --height 72 -o {d}/glass-reference.exr "
        "--png {d}/glass-reference.png --stats {d}/glass-reference.json",
        "$m render {d}/glass.gltf --method auto --width 96 --height 72 -o {d}/glass-auto.exr --png {d}/glass-auto.png "
        "--stats {d}/glass-auto.json",
        "t=$(python3 -c \"import json; print(json.load(open('{d}/glass-auto.json'))['wall_ms'] / 1000)\"); "
        "$m render {d}/glass.gltf --method pt --time $t --width 96 --height 72 -o {d}/glass-pt-equal.exr "
        "--png {d}/glass-pt-equal.png --stats {d}/glass-pt-equal.json",
        "$m render {d}/glass.gltf --method vpl --spp 16 --width 96 --height 72 -o {d}/glass-vpl.exr --png {d}/glass-vpl.png "
        "--stats {d}/glass-vpl.json",
        "$m render {d}/glass.gltf --method vpl --compensate --spp 16 --width 96 --height 72 -o {d}/glass-vpl-compensated.exr "
        "--png {d}/glass-vpl-compensated.png --stats {d}/glass-vpl-compensated.json",
        "for r in auto pt-equal vpl vpl-compensated; do $m compare {d}/glass-$r.exr {d}/glass-reference.exr --json > {d}/glass-$r-error.json; done",
    ], gallery_table([("glass", "a glass ball and a thin pane on a checker")],
                     GALLERY_RENDERS + (("vpl", "VPLs at their defaults, 16 spp"),
                                        ("vpl-compensated", "VPLs compensated, 16 spp"))),
        "`tools/make_material_scenes.py`'s glass scene at 96×72: the ball (`KHR_materials_volume`, absorbing a little "
        "red) shows the floor refracted and casts a caustic, which the VPL renders light-trace (docs/gltf.md, "
        "glass in each method). The floor seen through the ball and the pane gets the caustics that fall on it "
        "only from compensation paths, which also return what clamping removed: without them the VPL image is "
        "0.6–1.0 % dark, with them within 0.1 % of the reference, at more noise."),
    Measurement("visibility-cost", "What each visibility costs: the Cornell box", [
        "for vis in shadow-map hybrid ray; do $m render scenes/cornell-box.gltf --method vpl --lights 1024 --width 128 --height 128 --visibility $vis -o {d}/visibility-cost-$vis.exr --stats {d}/visibility-cost-$vis.json; done",
    ], visibility_cost_table, "128², 1024 VPLs."),
    Measurement("vpl-memory", "Device memory does not grow with the VPL count", [
        "$m render scenes/cornell-box.gltf --method vpl --lights 4096 --visibility shadow-map --width 32 --height 32 -o {d}/vpl-4k.exr --stats {d}/vpl-4k.json",
        "$m render scenes/cornell-box.gltf --method vpl --lights 262144 --visibility shadow-map --width 32 --height 32 -o {d}/vpl-256k.exr --stats {d}/vpl-256k.json",
    ], memory_table, "32² renders of the Cornell box."),
    Measurement("sweep-cornell-box", "What accuracy costs in time: the Cornell box, camera 0",
                sweep("sweep-cornell-box", "cornell-box.gltf", (64, 64), 300, 1), sweep_table,
                "Every method's ladder up to its first render slower than 3 s (points), and each method's progressive "
                "curve: one 20-s run of its cheapest setting, a row whenever its time has grown 1.25×."),
    Measurement("sweep-cornell-box-camera1", "What accuracy costs in time: the Cornell box, camera 1 (the light out of view)",
                sweep("sweep-cornell-box-camera1", "cornell-box.gltf", (64, 64), 300, 1, "--camera 1 "), sweep_table),
    Measurement("sweep-corner-light", "What accuracy costs in time: the corner light",
                sweep("sweep-corner-light", "corner-light.gltf", (64, 48), 1200, 2), sweep_table,
                "The reference: two 1200-s references, seeds 1 and 2, merged."),
    Measurement("row-column", "Row-column sampling against brute force, and how its time grows", [
        "/usr/bin/python3 tools/row_column_bench.py $m {d}/256 --size 256 --comparisons-only",
        "/usr/bin/python3 tools/row_column_bench.py $m {d}",
        "for s in corner kitchen concert; do /usr/bin/python3 tools/row_column_bench.py $m {d}/vsl-$s --scenes $s --comparisons-only --light-model vsl; done",
    ], row_column_table, "The same light set for both (the same --lights and --seed), `--direct-samples 4`, Cornell box camera 1."),
    Measurement("vsl", "Virtual spherical lights against the point-light compromises", [
        "/usr/bin/python3 tools/vsl_comparison.py $m {d}",
    ], embedded_table, "128×96, 4096 lights, against a 2048-spp path-traced reference."),
    Measurement("auto", "The automatic plan against every method, every bundled scene", [
        "/usr/bin/python3 tools/auto_plan_table.py $m {d} --size 64x48 --reference-time 60 --keep-references",
    ], embedded_table, "64×48, each against a 60-s `manylight reference`; the automatic render's time includes "
       "its pilot, and is the time the equal-time renders get."),
    Measurement("auto-long", "The automatic plan against every method where 60-s references cannot tell", [
        "/usr/bin/python3 tools/auto_plan_table.py $m {d} --size 64x48 --reference-time 900 --keep-references "
        "--scenes kitchen,concert-hall",
    ], embedded_table, "64×48, the kitchen and the concert hall, each against a 900-s `manylight reference` "
       "(the 60-s ones of the table above are as noisy as the errors they measure there)."),
    Measurement("auto-prediction", "The automatic plan's predicted error against the measured one", [
        "/usr/bin/python3 tools/auto_prediction_check.py $m {d}",
    ], embedded_table, "24×18, 256 lights, three seeds a scene, each against a reference of the unbiased estimator "
       "that converges there."),
    Measurement("many-light-families", "The many-light families against brute force on one light set", [
        "/usr/bin/python3 tools/family_comparison.py $m {d} --size 128 --lights 100000",
    ], embedded_table, "Brute force, row-column sampling, lightcuts and stochastic lightcuts (docs/methods/lightcuts.md) "
       "on the same 100k lights at 128², each against the brute-force image."),
    Measurement("many-light-families-256", "The many-light families against brute force at 256²", [
        "/usr/bin/python3 tools/family_comparison.py $m {d} --size 256 --lights 100000",
    ], embedded_table, "As the table above, at 256² (the size of the 2007 and 2005 papers' comparisons)."),
    Measurement("light-tree", "The path tracer's light choice on 100k emitters: by power, or through the light tree", [
        "/usr/bin/python3 tools/light_tree_comparison.py $m {d} --size 128 --seconds 20 --reference-seconds 300",
    ], embedded_table, "Two generated scenes (tools/make_lantern_field.py, tools/make_dense_mesh.py --emissive), "
       "equal time against a reference (docs/methods/pt.md#the-light-tree)."),
    Measurement("farm", "A frame on a Slurm cluster: the scheduler's overhead, and what merged seeds are worth", [
        "/usr/bin/python3 tools/slurm/farm_measurement.py $m {d}",
    ], embedded_table, "A one-node cluster on this machine (tools/slurm/local-cluster.sh; root, slurm-wlm and munge), "
       "docs/farm.md's scripts."),
    Measurement("bench", "The benchmark's standard suite", [
        "$m bench --suite standard --repeat 3 --json {d}/standard-lavapipe.json",
    ], lambda m: bench_table(m, "standard-lavapipe"), "Each pass's rate, and its counted floating-point work's share of the FMA peak."),
    Measurement("bench-specialised", "What shaders specialised to a diffuse scene save", [
        "MANYLIGHT_CACHE_DIR=$(mktemp -d) $m bench --suite standard --cases cornell-vpl-4k,cornell-vpl-4k-general --repeat 3 --json {d}/specialised-vs-general-lavapipe.json",
    ], specialised_table,
        "The Cornell box at 256², 4096 VPLs, medians of 3 runs, with an empty pipeline cache."),
]


def page():
    out = ["# Measurements", "",
           "Every measured table of manylight, written whole by `tools/measurements.py page` (run by "
           "`tools/make_docs.sh`) from the records under `docs/data/`: each names the build and machine "
           "its records ran on and the commands that made them. Times are wall-clock and GPU "
           "(timestamps) on the machine named; on lavapipe they vary from run to run by 10–30 %.", ""]
    out += [f"- [{m.title}](#{m.name})" for m in MEASUREMENTS] + [""]
    for m in MEASUREMENTS:
        rows, records = m.table(m)
        out += [f'<a id="{m.name}"></a>', f"## {m.title}", ""]
        if m.intro:
            out += [m.intro, ""]
        out += rows + [""]
        out += provenance(records, m.shell()) + [""]
    with open(PAGE, "w") as f:
        f.write("\n".join(out))
    print(f"wrote {os.path.relpath(PAGE, ROOT)}")


def run(names, binary):
    chosen = [m for m in MEASUREMENTS if not names or m.name in names]
    unknown = set(names) - {m.name for m in MEASUREMENTS}
    if unknown:
        sys.exit(f"unknown measurement(s): {', '.join(sorted(unknown))} (see `list`)")
    for m in chosen:
        os.makedirs(data(m.name), exist_ok=True)
        for command in m.shell():
            print(f"{m.name}: {command}", flush=True)
            subprocess.run(["bash", "-c", f"m={shlex.quote(binary)}; set -e; {command}"], cwd=ROOT, check=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", choices=["run", "page", "list"])
    parser.add_argument("names", nargs="*")
    parser.add_argument("--binary", default=os.path.join(ROOT, "build", "manylight"))
    args = parser.parse_intermixed_args()
    if args.what == "list":
        for m in MEASUREMENTS:
            print(f"{m.name:28} {m.title}")
    elif args.what == "run":
        run(args.names, os.path.abspath(args.binary))
    else:
        page()


if __name__ == "__main__":
    main()
