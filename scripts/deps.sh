#!/usr/bin/env bash
# Installs the Debian packages lamina needs; a quick no-op when all are present.
#
#   scripts/deps.sh render   what building lamina and rendering need (scripts/render)
#   scripts/deps.sh test     that, plus the tests' and benchmarks' peers (scripts/test; the default)
#
# One array per purpose. A new test peer goes into the test group's array for
# its purpose, or a new array added to `test` below.
set -euo pipefail
group=${1:-test}

# Building lamina and rendering offscreen (Mesa's llvmpipe through EGL or OSMesa).
build=(build-essential cmake ccache pkg-config python3 python3-glad)
gl=(libosmesa6-dev libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0)
# The libraries lamina links: maths, images, JSON, XML (VTK files), the
# readers' codecs, GDCM for DICOM, blosc, zstd and HDF5 for OME-Zarr and HDF5,
# civetweb (HTTP and WebSocket) and turbojpeg for lamina serve. civetweb's
# CMake package names its server program, so the configure step needs the
# civetweb package too.
libraries=(libglm-dev libstb-dev nlohmann-json3-dev libtinyxml2-dev zlib1g-dev liblz4-dev liblzma-dev libbz2-dev
           libgdcm-dev libblosc-dev libzstd-dev libhdf5-dev libcivetweb-dev civetweb libturbojpeg0-dev)

# The tests and the benchmarks: GoogleTest, Google Benchmark, clang's
# libFuzzer and sanitizers.
test_tools=(libgtest-dev libbenchmark-dev clang libclang-rt-14-dev)
# lamina-viewer (GLFW + Dear ImGui) and its screenshot test on a virtual X
# server (also the VTK peer's display); gnuplot draws the bench's plots.
viewer=(libglfw3-dev libimgui-dev xvfb xauth gnuplot-nox)
# lamina-mpi: OpenMPI, and ParaView's IceT compositor.
mpi=(libopenmpi-dev openmpi-bin paraview-dev)
# The Python module and its tests.
python=(pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest)
# Files written by the tools users have, and the peers the results are
# checked against: VTK's writers and mappers, teem's unu, pydicom's DICOM
# files, zarr-python's and h5py's OME-Zarr and HDF5 files, ParaView's presets
# and pvbatch; scikit-image's marching cubes and GNU time for the isosurface
# benchmark; VolPack, the shear-warp peer of the bench.
peers=(python3-vtk9 python3-skimage time teem-apps python3-pydicom python3-zarr python3-numcodecs python3-h5py
       paraview libvolpack1-dev)
# The ParaView plugin (plugins/paraview/): the libraries paraview-dev's CMake
# package names but does not depend on.
paraview_plugin=(paraview-dev libglew-dev libutfcpp-dev libdouble-conversion-dev libtiff-dev libfreetype-dev)
# lamina serve's tests: a WebSocket client in Python and a real browser.
serve=(python3-websocket chromium)

case $group in
  render) packages=("${build[@]}" "${gl[@]}" "${libraries[@]}") ;;
  test)
    packages=("${build[@]}" "${gl[@]}" "${libraries[@]}"
              "${test_tools[@]}" "${viewer[@]}" "${mpi[@]}" "${python[@]}" "${peers[@]}"
              "${paraview_plugin[@]}" "${serve[@]}") ;;
  *) echo "deps.sh: unknown group '$group' (render or test)" >&2; exit 2 ;;
esac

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
if [[ $group == test ]]; then
  # ParaView's Python for the preset tests (python3-paraview conflicts with python3-vtk9).
  "$(dirname "$0")/install_paraview_python.sh"
fi
