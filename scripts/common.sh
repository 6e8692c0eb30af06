# Shared by scripts/demo and scripts/test: install missing Debian packages, configure and build.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

# Build needs and what the tests and charts use (h5py/matplotlib read results, as users do).
PACKAGES=(build-essential cmake libtbb-dev libeigen3-dev libhdf5-dev doctest-dev libtomlplusplus-dev
          libcli11-dev python3 python3-numpy python3-h5py python3-matplotlib)
# What `scripts/test --paraview` adds: pvpython/pvbatch (python3-paraview is only recommended by
# paraview) and a virtual X server for pvbatch's rendering.
PARAVIEW_PACKAGES=(paraview python3-paraview xvfb xauth)

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "slurry: missing Debian packages: ${missing[*]}" >&2
    echo "slurry: run as root, or: sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "slurry: installing ${missing[*]}"
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# build DIR BUILD_TYPE [extra cmake args]
build() {
  local dir=$1 type=$2
  shift 2
  cmake -S "$ROOT" -B "$ROOT/$dir" -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
  cmake --build "$ROOT/$dir" -j "$(nproc)"
}
