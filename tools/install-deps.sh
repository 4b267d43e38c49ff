#!/usr/bin/env bash
# Installs manylight's build and test dependencies from Debian 12 packages, non-interactively.
# Does nothing (and needs no network) when every package is already present.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  glslang-tools glslang-dev
  libglm-dev libtinygltf-dev nlohmann-json3-dev
  libopenexr-dev libstb-dev libgtest-dev
  libdraco-dev libmeshoptimizer-dev  # compressed glTF meshes (Draco, meshoptimizer)
  python3 python3-matplotlib
  slurm-wlm munge  # the farm scripts' cluster test (tests/slurm_cluster_test.sh: a one-node cluster)
  # the sanitizer and fuzzer job (tools/run-sanitizers.sh): clang, its libFuzzer/ASan/UBSan runtimes (only
  # recommended by clang-14, so --no-install-recommends would skip them) and llvm-symbolizer (llvm-14) for
  # reports with file and line
  clang-14 libclang-rt-14-dev llvm-14
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages and not root; run as root: apt-get install ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
