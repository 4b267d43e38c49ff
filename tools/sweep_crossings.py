#!/usr/bin/env python3
"""Where each progressive curve of a `manylight sweep --progressive` crosses the path tracer's.

    python3 tools/sweep_crossings.py DIR/results.json      # a markdown table on stdout

A progressive curve ("NAME progressive") is one render's relMSE against its wall time. Two curves are
compared over the times both cover, each interpolated piecewise linearly in (log t, log relMSE); every
sign change of their difference is a crossing, its time interpolated in log t. The table says, per
curve, which is lower where they start to overlap, every crossing, and which is lower at the end.
"""
import json
import math
import sys

PATH_TRACER = "pt progressive"


def progressive_curves(rows):
    """{curve name: [(seconds, relMSE), ...] sorted by time} for the progressive curves."""
    curves = {}
    for r in rows:
        if r["curve"].endswith(" progressive") and r["rel_mse"] > 0:
            curves.setdefault(r["curve"], []).append((r["wall_ms"] / 1000, r["rel_mse"]))
    return {name: sorted(points) for name, points in curves.items()}


def log_interpolate(points, t):
    """log relMSE of the curve at time t (inside its range), linear in log t between its points."""
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if t0 <= t <= t1:
            if t1 == t0:
                return math.log(e0)
            f = (math.log(t) - math.log(t0)) / (math.log(t1) - math.log(t0))
            return (1 - f) * math.log(e0) + f * math.log(e1)
    return math.log(points[-1][1]) if t >= points[-1][0] else math.log(points[0][1])


def crossings(curve, reference):
    """(times where `curve` crosses `reference`, sign at the first shared time, sign at the last, the
    shared range): sign -1 where `curve` is lower (better)."""
    start, end = max(curve[0][0], reference[0][0]), min(curve[-1][0], reference[-1][0])
    if start >= end:
        return [], 0, 0, (start, end)
    times = sorted({start, end} | {t for t, _ in curve + reference if start <= t <= end})
    diff = [log_interpolate(curve, t) - log_interpolate(reference, t) for t in times]
    found = []
    for (t0, d0), (t1, d1) in zip(zip(times, diff), zip(times[1:], diff[1:])):
        if d0 * d1 < 0:
            f = d0 / (d0 - d1)
            found.append(math.exp((1 - f) * math.log(t0) + f * math.log(t1)))
    sign = lambda d: -1 if d < 0 else 1  # noqa: E731
    return found, sign(diff[0]), sign(diff[-1]), (start, end)


def table(doc):
    curves = progressive_curves(doc["results"])
    if PATH_TRACER not in curves:
        return "no '%s' curve in this sweep (run it with --methods pt,... --progressive SECONDS)\n" % PATH_TRACER
    pt = curves[PATH_TRACER]
    word = {-1: "below", 1: "above"}
    lines = ["| curve | compared over (s) | at the start | crosses the path tracer at (s) | at the end |",
             "|---|---|---|---|---|"]
    for name, points in sorted(curves.items()):
        if name == PATH_TRACER:
            continue
        found, first, last, (start, end) = crossings(points, pt)
        if first == 0:
            lines.append("| %s | no shared time | | | |" % name)
            continue
        at = ", ".join("%.3g" % t for t in found) if found else "never"
        lines.append("| %s | %.3g–%.3g | %s | %s | %s |" % (name, start, end, word[first], at, word[last]))
    own = doc.get("reference_estimated_rel_mse")
    lowest = min(e for points in curves.values() for _, e in points)
    note = ("reference: %s, its own estimated relMSE %s; the lowest error measured %.3g\n"
            % (doc.get("reference", "?"), "%.3g" % own if own is not None else "not recorded", lowest))
    return "\n".join(lines) + "\n\n" + note


def main(path):
    with open(path) as f:
        doc = json.load(f)
    sys.stdout.write(table(doc))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
