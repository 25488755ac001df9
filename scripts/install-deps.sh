#!/usr/bin/env bash
# Installs every Debian package justask needs. Idempotent: does nothing (and needs no
# network) when everything is already installed.
set -euo pipefail

PACKAGES=(
  # toolchain and test/bench frameworks
  build-essential cmake pkg-config git clang-format
  libgtest-dev libgmock-dev libbenchmark-dev
  # general C++ libraries
  nlohmann-json3-dev libcli11-dev libeigen3-dev libcpp-httplib-dev libhdf5-dev
  # scene
  libassimp-dev liburdfdom-dev liburdfdom-headers-dev
  # renderer
  libosmesa6-dev libegl-dev libegl1-mesa-dev libgl-dev libgles-dev libembree-dev
  # features
  libopencv-dev libonnx-dev libprotobuf-dev protobuf-compiler
  # agent / train (libtorch, CPU) and a fast BLAS for it
  libtorch-dev libopenblas0-pthread
  # test helpers run with /usr/bin/python3
  python3-onnx python3-numpy python3-h5py
  # the web app's browser tests (headless, driven through the DevTools protocol)
  chromium
  # the Python modules (python/) and their tests
  pybind11-dev python3-dev python3-pytest
  # `make fuzz`: libFuzzer harnesses with AddressSanitizer and UBSan
  clang-14 libclang-rt-14-dev
  # the sharded jobs across processes and machines (mpirun; docs/SCALING.md)
  openmpi-bin libopenmpi-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
