#!/usr/bin/env bash
# Installs every Debian 12 package that pbf's build, tests and examples need.
# Idempotent and non-interactive: safe to run on every CI start.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo
  libopenvdb-dev libtbb-dev libblosc-dev libboost-iostreams-dev
  libassimp-dev            # mesh colliders and fluid: OBJ, PLY, STL
  libvtk9-dev
  libyaml-cpp-dev libyaml-dev
  libcli11-dev
  libosmesa6-dev libpng-dev
  catch2
  python3
  openmpi-bin libopenmpi-dev   # runs across MPI ranks (mpirun -np N pbf run ...)
  slurm-wlm munge          # the farm recipe's test runs a real single-node Slurm
  blender python3-numpy python3-yaml   # the Blender importer's test (headless, Cycles on the CPU)
  paraview xvfb xauth      # the ParaView script's test (pvbatch under xvfb-run)
)

# python3-paraview conflicts with python3-vtk9, which libvtk9-dev needs: pbf's ParaView test uses
# its modules unpacked into a private folder instead of installing the package.
paraview_python=/opt/pbf/paraview-python
unpack_paraview_python() {
  [ -d "$paraview_python/usr/lib/python3/dist-packages/paraview" ] && return 0
  local tmp
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get download python3-paraview >/dev/null 2>&1) || { rm -rf "$tmp"; return 1; }
  $SUDO mkdir -p "$paraview_python"
  $SUDO dpkg-deb -x "$tmp"/python3-paraview_*.deb "$paraview_python"
  rm -rf "$tmp"
  echo "install-deps: python3-paraview's modules unpacked into $paraview_python"
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  unpack_paraview_python || echo "install-deps: could not unpack python3-paraview (the ParaView test will skip)"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
unpack_paraview_python || echo "install-deps: could not unpack python3-paraview (the ParaView test will skip)"
