#!/usr/bin/python3
"""The hot-reload latency of `manylight watch`: from saving a one-line change to a shader (by
rename, as editors do) to the new image on disk.

    tools/watch_latency.py BUILD/manylight [--shader gather_vpls] [--replace FROM --by TO]
                           [--scene scenes/cornell-box.gltf] [--repeat 3] [render options...]

Copies shaders/ to a temporary folder, starts `watch` on it, waits for the first image, then `--repeat`
times makes a one-line code change to the shader's .comp (FROM replaced by TO, where {n} in TO is the
edit's number: by default the gather's clamped sum scaled by 1 + n 1e-7, so that its SPIR-V, and with it
the pipeline cache's key, changes every time) and times the wait until the EXR's modification time changes. Prints each latency and watch's own line for it.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def wait_for(predicate, seconds):
    end = time.time() + seconds
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("binary")
    parser.add_argument("--shader", default="gather_vpls")
    parser.add_argument("--scene", default=os.path.join(ROOT, "scenes", "cornell-box.gltf"))
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--replace", default="sum += full * w1;")
    parser.add_argument("--by", default="sum += full * (w1 * (1.0 + {n}e-7));")
    a, render_options = parser.parse_known_args()
    work = tempfile.mkdtemp(prefix="manylight-watch-")
    shaders = os.path.join(work, "shaders")
    shutil.copytree(os.path.join(ROOT, "shaders"), shaders)
    source = next(os.path.join(d, f) for d, _, files in os.walk(shaders) for f in files if f == a.shader + ".comp")
    out, log_path = os.path.join(work, "out.exr"), os.path.join(work, "watch.log")
    log = open(log_path, "w")
    watch = subprocess.Popen([a.binary, "watch", a.scene, "-o", out, "--shader-dir", shaders] + render_options,
                             stdout=log, stderr=subprocess.STDOUT)
    try:
        if not wait_for(lambda: "watch: first render" in open(log_path).read(), 600):
            sys.exit("no first render:\n" + open(log_path).read())
        with open(source) as f:
            original = f.read()
        if a.replace not in original:
            sys.exit("%s has no %r" % (source, a.replace))
        for i in range(a.repeat):
            before = os.stat(out).st_mtime_ns
            lines = open(log_path).read().count("watch: recompiled")
            with open(source + ".swp", "w") as f:
                f.write(original.replace(a.replace, a.by.replace("{n}", str(i + 1)), 1))
            start = time.time()
            os.rename(source + ".swp", source)
            if not wait_for(lambda: os.stat(out).st_mtime_ns != before and
                            open(log_path).read().count("watch: recompiled") > lines, 600):
                sys.exit("no new image:\n" + open(log_path).read())
            latency = time.time() - start
            line = [x for x in open(log_path).read().splitlines() if x.startswith("watch: recompiled")][-1]
            print("edit %d: %.2f s from the save to the new image; %s" % (i, latency, line), flush=True)
    finally:
        watch.send_signal(2)
        watch.wait(60)
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
