#!/usr/bin/env bash
# Install granshear's build and run dependencies from Debian 12 packages (needs root or sudo).
set -euo pipefail
packages=(
  build-essential cmake git pkg-config
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libboost-math-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libhdf5-dev
  libfmt-dev
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py python3-pandas snakemake
  # the Python interface (python/, docs/python.md): the pybind11 module, its tests (pytest), the
  # example notebook run headless (nbclient + the ipykernel kernel), and its installation
  pybind11-dev python3-dev python3-pytest python3-nbclient python3-nbformat python3-ipykernel
  python3-matplotlib-inline python3-setuptools python3-wheel python3-pip
  # style and lint (scripts/lint.sh, .pre-commit-config.yaml) and compiler caching
  clang-format-14 clang-tidy-14 python3-flake8 ccache
  # fuzzing (fuzz/build_and_run.sh): clang with libFuzzer and the sanitizer runtimes, and
  # llvm-symbolizer (llvm-14) for readable sanitizer stack traces
  clang-14 libclang-rt-14-dev llvm-14
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: run as root (or install sudo)" >&2; exit 1; }
  sudo=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
