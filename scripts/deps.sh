#!/usr/bin/env bash
# Installs the Debian packages lamina needs; quick no-op when all are present.
set -euo pipefail
packages=(
  build-essential cmake ccache pkg-config python3 python3-glad
  libosmesa6-dev libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0
  libglfw3-dev libimgui-dev libglm-dev libstb-dev nlohmann-json3-dev libtinyxml2-dev zlib1g-dev
  libgtest-dev libbenchmark-dev clang libclang-rt-14-dev
  xvfb xauth gnuplot-nox
  libopenmpi-dev openmpi-bin paraview-dev
  liblz4-dev liblzma-dev libbz2-dev python3-vtk9 teem-apps
  libgdcm-dev python3-pydicom
  libblosc-dev libzstd-dev libhdf5-dev python3-zarr python3-numcodecs python3-h5py
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest
  paraview
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "lamina: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  # Waits for another apt or dpkg run to finish rather than failing on its lock.
  apt-get -o DPkg::Lock::Timeout=1200 update -q >/dev/null
  apt-get -o DPkg::Lock::Timeout=1200 install -y -q --no-install-recommends "${missing[@]}" >/dev/null
fi
# ParaView's Python for the preset tests (python3-paraview conflicts with python3-vtk9).
"$(dirname "$0")/install_paraview_python.sh"
