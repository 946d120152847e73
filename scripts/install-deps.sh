#!/usr/bin/env bash
# Installs exactly the Debian 12 packages graspcue needs to build, test and benchmark.
# Idempotent: packages already present are skipped; nothing is downloaded outside Debian's archive.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git python3
  libbullet-dev libembree-dev libeigen3-dev libopencv-dev libassimp-dev
  libnlopt-dev libnlopt-cxx-dev libcli11-dev libtbb-dev libtomlplusplus-dev nlohmann-json3-dev
  zlib1g-dev libgtest-dev libgmock-dev libbenchmark-dev
  clang clang-format clang-tidy libclang-rt-14-dev
  gnuplot-nox
)
# Optional extras for the slow cluster test (issue 8): installed only when asked.
if [[ "${GRASPCUE_WITH_SLURM:-0}" == "1" ]]; then
  PACKAGES+=(slurm-wlm munge)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
