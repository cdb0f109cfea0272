#!/usr/bin/env bash
# Benchmark-only dependencies, on top of scripts/install-deps.sh: the reference
# thinning implementations (scikit-image, OpenCV with ximgproc) that
# bench/prep_reference.py times, matplotlib for bench/plot_scaling.py, and perf
# for profiling. Never linked into dpnav; CI does not need them.
# Usage (as root on Debian 12): bash scripts/install-bench-deps.sh
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends \
  python3-skimage python3-opencv python3-matplotlib linux-perf
