#!/usr/bin/env bash
# Installs the Debian 12 packages dpnav builds, tests and benchmarks with.
# Usage: bash scripts/install-deps.sh            (as root, or with sudo available)
#        bash scripts/install-deps.sh --build    only what building the programs
#                                                needs (docker/Dockerfile's build stage)
# The one list of packages: CI, developers and the image's build stage all take
# theirs from here (scripts/check-deploy.sh checks every name has a candidate).
set -euo pipefail

# Building dpnav-server, dpnav and dpnav-loadtest (no tests, no benchmarks).
BUILD_PACKAGES=(
  # Toolchain
  build-essential cmake ninja-build pkg-config ccache
  # Libraries
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libabsl-dev libspdlog-dev libfmt-dev libeigen3-dev libyaml-cpp-dev
  libcivetweb-dev nlohmann-json3-dev libxxhash-dev libssl-dev
)

# Everything else a developer or CI runs.
DEV_PACKAGES=(
  git
  # Tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev openssl libexpat1-dev
  # Source checks (scripts/check-format.sh)
  clang-format-14
  # Pictures (SVG to PNG)
  librsvg2-bin
  python3 python3-grpcio python3-grpc-tools python3-yaml
  # Fuzzers (preset fuzz: libFuzzer, ASan, UBSan)
  clang-14 libclang-rt-14-dev
  # Deployment checks (scripts/check-deploy.sh needs no Docker engine;
  # scripts/check-compose.sh installs docker.io and debootstrap itself)
  docker-compose
)

case "${1:-}" in
  "") PACKAGES=("${BUILD_PACKAGES[@]}" "${DEV_PACKAGES[@]}") ;;
  --build) PACKAGES=("${BUILD_PACKAGES[@]}") ;;
  *) echo "usage: $0 [--build]" >&2; exit 2 ;;
esac

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${PACKAGES[@]}"
