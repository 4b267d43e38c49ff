#!/usr/bin/env bash
# Regenerates the figures and numbers of README.md under docs/: the clamping side-by-side on the
# corner-light scene, the VPL error ladder on the Cornell box, and the error-against-time sweeps of both
# bundled scenes. About 1.5 hours on lavapipe (2 cores); run after the build (README command 1).
set -euo pipefail
cd "$(dirname "$0")/.."
m=build/manylight
d=docs
mkdir -p $d

# Clamping: no clamping / automatic clamping / path-traced reference (stats carry the energy removed).
$m render scenes/corner-light.gltf --method vpl --lights 4096 --clamp off --width 192 --height 144 \
  -o $d/corner-vpl-unclamped.exr --png $d/corner-vpl-unclamped.png --stats $d/corner-vpl-unclamped.json
$m render scenes/corner-light.gltf --method vpl --lights 4096 --width 192 --height 144 \
  -o $d/corner-vpl-clamped.exr --png $d/corner-vpl-clamped.png --stats $d/corner-vpl-clamped.json
$m render scenes/corner-light.gltf --method vpl --lights 4096 --compensate --width 192 --height 144 \
  -o $d/corner-vpl-compensated.exr --png $d/corner-vpl-compensated.png --stats $d/corner-vpl-compensated.json
$m render scenes/corner-light.gltf --spp 2048 --width 192 --height 144 \
  -o $d/corner-pt.exr --png $d/corner-pt.png --stats $d/corner-pt.json

# Instant radiosity against the path tracer on the Cornell box, 256x256.
$m render scenes/cornell-box.gltf --spp 1024 --width 256 --height 256 -o $d/cornell-pt.exr --stats $d/cornell-pt.json
# 256k VPLs on 32x32 use the same device memory as 4k (stats: peak_device_memory_bytes).
$m render scenes/cornell-box.gltf --method vpl --lights 262144 --width 32 --height 32 -o $d/vpl-256k.exr --stats $d/vpl-256k.json
$m render scenes/cornell-box.gltf --method vpl --lights 4096 --width 32 --height 32 -o $d/vpl-4k.exr --stats $d/vpl-4k.json
for n in 1024 4096 16384; do
  $m render scenes/cornell-box.gltf --method vpl --lights $n --width 256 --height 256 \
    -o $d/cornell-vpl-$n.exr --stats $d/cornell-vpl-$n.json
  $m compare $d/cornell-vpl-$n.exr $d/cornell-pt.exr --json > $d/cornell-vpl-$n-error.json
done

# Shadow maps against shadow rays on the Cornell box: pairs that cross 0.5, mean |V_map - V_ray|, energy moved.
for size in 32 128; do
  $m render scenes/cornell-box.gltf --method vpl --lights 256 --width 64 --height 64 --visibility compare \
    --shadow-map-size $size -o $d/visibility-$size.exr --stats $d/visibility-$size.json
done
# A camera inside a closed box lit from outside: what each visibility lets in (exact answer: 0).
$m render scenes/closed-box.gltf --method pt --spp 1 --max-depth 1 --width 32 --height 32 -o $d/closed-box-zero.exr
for vis in shadow-map hybrid ray; do
  for size in 32 128; do
    for comp in "" --compensate; do
      name=closed-box-$vis-$size${comp:+-compensated}
      $m render scenes/closed-box.gltf --method vpl --lights 1024 --width 32 --height 32 --visibility $vis \
        --shadow-map-size $size $comp -o $d/$name.exr --stats $d/$name.json
      $m compare $d/$name.exr $d/closed-box-zero.exr --json > $d/$name-error.json
    done
  done
done
# What hybrid visibility costs: the Cornell box, 128x128, 1024 VPLs, each visibility.
for vis in shadow-map hybrid ray; do
  $m render scenes/cornell-box.gltf --method vpl --lights 1024 --width 128 --height 128 --visibility $vis \
    -o $d/visibility-cost-$vis.exr --stats $d/visibility-cost-$vis.json
done

# The foundation's figures: path-tracing throughput and BVH rays per second.
$m render scenes/cornell-box.gltf -o $d/pt-throughput.exr --spp 64 --width 256 --height 256 --stats $d/pt-throughput.json
$m raybench scenes/cornell-box.gltf --repeat 16 > $d/raybench.txt

# What accuracy costs in time.
# Per scene: a reference with its own stated error (manylight reference, 300 s; for the corner light two
# of 1200 s, seeds 1 and 2, merged: its mirror box's glint of the hot corner keeps even compensated VPLs'
# error at 0.0014 after 1200 s), then every method's ladder (up to its first render slower than 3 s) and
# its progressive curve (one 20-s run), and the times at which each progressive curve crosses the path
# tracer's (crossings.md). 8 to 45 minutes a scene.
sweep_scene() {  # DIR SCENE WIDTH HEIGHT REFERENCE_SECONDS REFERENCE_RUNS [scene options]
  local out=$d/$1 scene=$2 w=$3 h=$4 seconds=$5 runs=$6
  shift 6
  mkdir -p $out
  local parts=()
  for seed in $(seq 1 $runs); do
    $m reference $scene "$@" --width $w --height $h --time $seconds --seed $seed -o $out/reference-$seed.exr
    parts+=($out/reference-$seed.exr)
  done
  if [ $runs -gt 1 ]; then
    $m merge "${parts[@]}" -o $out/reference.exr
    rm "${parts[@]}"
  else
    mv ${parts[0]} $out/reference.exr
  fi
  $m sweep $scene "$@" --out $out --width $w --height $h --reference $out/reference.exr \
    --methods pt,vpl,vpl-compensated,vsl,mrcs --budget 3 --progressive 20
  python3 tools/sweep_crossings.py $out/results.json > $out/crossings.md
}
sweep_scene sweep-cornell-box scenes/cornell-box.gltf 64 64 300 1
sweep_scene sweep-cornell-box-camera1 scenes/cornell-box.gltf 64 64 300 1 --camera 1
sweep_scene sweep-corner-light scenes/corner-light.gltf 64 48 1200 2
