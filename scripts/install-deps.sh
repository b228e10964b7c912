#!/usr/bin/env bash
# Installs what flatquad needs from Debian 12's packages, and nothing when it is all present.
# Idempotent: safe to run before every build. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config     # toolchain
  libeigen3-dev                        # flatquad::flatquad
  coinor-libipopt-dev                  # flatquad::ipopt (Ipopt 3.11 with MUMPS)
  libnlopt-cxx-dev                     # flatquad::nlopt
  libsundials-dev                      # flatquad::cvode (SUNDIALS 6.4)
  libyaml-cpp-dev libcli11-dev libmuparser-dev nlohmann-json3-dev   # the command-line tools
  libgtest-dev libbenchmark-dev        # tests and benchmarks
  python3 python3-matplotlib python3-pil   # figures, the animated GIF (Pillow writer)
  python3-dev python3-venv pybind11-dev python3-numpy   # the Python package (docs/python.md)
  python3-pytest python3-yaml          # its tests
  clang libclang-rt-14-dev             # libFuzzer targets
  clang-format                         # the format check (scripts/check_format.sh)
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
