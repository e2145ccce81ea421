#!/usr/bin/env bash
# Installs the Debian 12 packages Habanero needs. Idempotent: packages already present are not
# reinstalled and apt's lists are refreshed only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libode-dev          # ODE 0.16, double precision (Debian builds dDOUBLE)
  libeigen3-dev
  libtinyxml2-dev
  libgtest-dev libgmock-dev
  libcli11-dev
  nlohmann-json3-dev
  libopencv-dev       # camera rendering and perception, images, video
  zlib1g-dev          # CRC-32 of the provenance chunk in PNG pictures
  libzip-dev          # run recordings (ZIP archives of CSV tables)
  libceres-dev        # calibration (issue 6)
  libboost-math-dev   # distributions for Iterated F-race
  r-cran-irace        # stock irace 3.5, driven through `habanero target-runner`
  openmpi-bin libopenmpi-dev  # MPI evaluation backend
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python binding and its tests
  python3-matplotlib  # the README's Python example plots a trajectory
  libcpp-httplib-dev  # habanero serve (the browser viewer's local web server)
  chromium fonts-dejavu-core  # the viewer's tests drive headless Chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
