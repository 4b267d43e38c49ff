#!/usr/bin/env python3
"""Plots a `manylight sweep` result: relative MSE against time, log-log, one curve per method variant,
the Pareto front (no other setting is both faster and more accurate) marked. Progressive curves (one
render sampled as it runs) are lines labelled at their end, their crossings of the path tracer's marked
(tools/sweep_crossings.py); the reference's own estimated error, where recorded, is a dotted line.

    python3 tools/plot_sweep.py DIR/results.json OUT_STEM   # writes OUT_STEM.png and OUT_STEM.svg
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sweep_crossings  # noqa: E402  (beside this file)


def pareto(points):
    """The points (seconds, error, ...) not dominated by another that is faster and no less accurate."""
    front, best = [], float("inf")
    for p in sorted(points, key=lambda p: (p[0], p[1])):
        if p[1] < best:
            front.append(p)
            best = p[1]
    return front


def main(results_path, stem):
    with open(results_path) as f:
        doc = json.load(f)
    rows = doc["results"]
    fig, ax = plt.subplots(figsize=(7, 5))
    curves = {}
    for r in rows:
        curves.setdefault(r["curve"], []).append(r)
    for name, pts in curves.items():
        pts.sort(key=lambda r: r["wall_ms"])
        progressive = name.endswith(" progressive")
        ax.plot([r["wall_ms"] / 1000 for r in pts], [max(r["rel_mse"], 1e-12) for r in pts],
                "-" if progressive else "o-", linewidth=2 if progressive else 1, label=name)
        for r in pts[-1:] if progressive else pts:
            ax.annotate(r["label"], (r["wall_ms"] / 1000, max(r["rel_mse"], 1e-12)), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    lines = sweep_crossings.progressive_curves(rows)
    if sweep_crossings.PATH_TRACER in lines:
        for name, points in lines.items():
            if name != sweep_crossings.PATH_TRACER:
                for t in sweep_crossings.crossings(points, lines[sweep_crossings.PATH_TRACER])[0]:
                    ax.axvline(t, color="grey", linestyle=":", linewidth=0.8)
    if doc.get("reference_estimated_rel_mse"):
        ax.axhline(doc["reference_estimated_rel_mse"], color="k", linestyle=":", linewidth=1,
                   label="the reference's own error (estimated)")
    front = pareto([(r["wall_ms"] / 1000, max(r["rel_mse"], 1e-12)) for r in rows])
    ax.step([p[0] for p in front], [p[1] for p in front], "k--", where="post", linewidth=1, label="Pareto front")
    ax.scatter([p[0] for p in front], [p[1] for p in front], s=80, facecolors="none", edgecolors="k")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel("relative MSE against the reference (epsilon %g)" % doc.get("rel_mse_epsilon", 0.01))
    ax.set_title("%s, %dx%d, %s" % (doc["scene"], doc["width"], doc["height"], doc["device"]["name"]), fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(stem + ".png", dpi=120)
    fig.savefig(stem + ".svg")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
