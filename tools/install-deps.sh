#!/usr/bin/env bash
# Installs everything jamflow needs on a fresh Debian 12 machine (run as root).
# Every library is a Debian package; nothing is downloaded from elsewhere.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends \
  g++ make cmake pkg-config git ca-certificates clang-format \
  petsc-dev libopenmpi-dev openmpi-bin libhdf5-openmpi-dev libmetis-dev libgtest-dev \
  libopenblas0-serial \
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libfmt-dev libgsl-dev \
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py
