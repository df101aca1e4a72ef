#!/usr/bin/env bash
# Installs every Debian 12 package pnsimp needs to build, test and benchmark. Idempotent: when
# everything is already installed it changes nothing. Run as root (or with sudo available).
set -euo pipefail

packages=(
  g++ make cmake pkg-config ca-certificates
  libeigen3-dev        # small dense solves (quadric minimisation, curvature tensors)
  libcli11-dev         # command-line parsing
  libfmt-dev           # output formatting
  nlohmann-json3-dev   # --json reports, glTF JSON (through tinygltf)
  libtinygltf-dev      # glTF 2.0 / GLB reading and writing
  libstb-dev           # image headers tinygltf includes
  zlib1g-dev           # *.gz reading and writing
  libembree-dev        # BVH: closest-point queries of the measurement, the fit and the attribute transfer
  libcgal-dev          # the tests' exact reference distances, the benchmarks' CGAL simplifiers
  libsuitesparse-dev   # CHOLMOD: the fit's sparse Cholesky factorization
  libopenblas0-serial  # BLAS under CHOLMOD's supernodes (serial: results independent of BLAS threads)
  libtbb-dev           # threads (tessellation, measurement, per-vertex passes)
  libgtest-dev         # unit tests
  libbenchmark-dev     # micro-benchmarks
  libmeshoptimizer-dev # reference simplifier, linked only into the benchmarks
  libosmesa6-dev       # off-screen OpenGL (Mesa) for `pnsimp render` and `figure`, no display needed
  clang libclang-rt-14-dev  # libFuzzer for the fuzz targets (scripts/fuzz.sh)
  pybind11-dev python3-dev  # the Python package (python/), for Debian's /usr/bin/python3
  python3-numpy        # the Python package's arrays
  python3-pytest       # the Python package's tests
  python3-distributed  # pnsimp.dask: tiles and batches as tasks on a Dask cluster
  libboost-dev         # base64 of the data `pnsimp view` embeds in its page (Boost.Serialization's iterators)
  chromium             # the viewer's browser test: a real browser, headless (tests/viewer)
)
# Node.js and npm run the viewer's browser test (puppeteer-core from npm drives Debian's chromium).
# Debian's own only where none is installed: a NodeSource Node.js carries its npm and would
# conflict with Debian's npm package.
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "install-deps: run as root (missing: ${missing[*]})" >&2; exit 1; }
    SUDO=sudo
  fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${packages[@]}"
fi

# puppeteer-core, at the version tests/viewer/package-lock.json pins, into tests/viewer/node_modules.
viewer="$(cd "$(dirname "$0")/../tests/viewer" && pwd)"
if [ ! -f "$viewer/node_modules/puppeteer-core/package.json" ]; then
  echo "install-deps: npm ci in tests/viewer (puppeteer-core, for the viewer's browser test)"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
fi
