#!/usr/bin/env bash
# Installs the Debian 12 packages dpnav builds, tests and benchmarks with.
# Usage: bash scripts/install-deps.sh   (as root, or with sudo available)
set -euo pipefail

PACKAGES=(
  # Toolchain
  build-essential cmake ninja-build pkg-config git ccache
  # Libraries
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev libfmt-dev libeigen3-dev libyaml-cpp-dev
  libcivetweb-dev nlohmann-json3-dev libxxhash-dev libssl-dev
  # Tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev openssl libexpat1-dev
  # Source checks (scripts/check-format.sh)
  clang-format-14
  # Pictures (SVG to PNG)
  librsvg2-bin
  python3 python3-grpcio python3-grpc-tools python3-yaml
  # Fuzzers (preset fuzz: libFuzzer, ASan, UBSan)
  clang-14 libclang-rt-14-dev
  # Deployment checks (no Docker engine needed)
  docker-compose
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${PACKAGES[@]}"
