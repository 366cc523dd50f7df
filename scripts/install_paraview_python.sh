#!/usr/bin/env bash
# ParaView's Python modules for the preset tests (scripts/paraview_python.sh).
# Debian's python3-paraview conflicts with python3-vtk9 (both ship
# dist-packages/vtkmodules): where python3-vtk9 is installed, the package's
# modules are unpacked into /opt/lamina/paraview-python instead, to run under
# pvbatch (package paraview) without touching the system's vtkmodules.
set -euo pipefail
private=${LAMINA_PARAVIEW_PYTHON:-/opt/lamina/paraview-python}
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
if installed python3-paraview || [[ -d "$private/paraview" ]]; then exit 0; fi
export DEBIAN_FRONTEND=noninteractive
if ! installed python3-vtk9; then
  apt-get -o DPkg::Lock::Timeout=1200 install -y -q --no-install-recommends python3-paraview >/dev/null
  exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && apt-get -o DPkg::Lock::Timeout=1200 download -q python3-paraview >/dev/null 2>&1)
dpkg-deb -x "$work"/python3-paraview_*.deb "$work/root"
mkdir -p "$(dirname "$private")"
rm -rf "$private.partial"
mv "$work/root/usr/lib/python3/dist-packages" "$private.partial"
mv "$private.partial" "$private"
echo "lamina: unpacked python3-paraview's modules into $private (python3-vtk9 holds the system's vtkmodules)" >&2
