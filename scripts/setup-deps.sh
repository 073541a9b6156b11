#!/usr/bin/env bash
# Installs the Debian 12 packages exorehab needs, or says exactly how to.
# Run as root: apt-get installs what is missing. Otherwise: prints the command and fails.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev            # exorehab::core
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  coinor-libipopt-dev      # comparison baseline of `exorehab bench plan`
  libmujoco-dev libmujoco-samples libqhull-dev  # mujocoConfig.cmake names libqhull_r headers
  python3-matplotlib python3-numpy
  pybind11-dev python3-dev python3-pytest  # the Python module (bindings/python) and its tests
  clang libclang-rt-14-dev # libFuzzer target
  slurm-wlm munge          # tests/scripts/slurm_campaign.sh: a private Slurm cluster (scripts/slurm)
  libosmesa6-dev ffmpeg    # exorehab render / walk --video: offscreen OpenGL, H.264 encoding
  libglfw3-dev xvfb        # exorehab view: its window; Xvfb for it on a headless machine
  chromium                 # tests/scripts/report_html.sh: renders the HTML report headless
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: missing Debian packages. Run:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
