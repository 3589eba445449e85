#!/usr/bin/env bash
# Installs the Debian packages pdamp needs, but only those that are missing.
# Every dependency of the project is listed here and nowhere else; docs/dependencies.md says why each one is needed.
#   scripts/setup.sh          what make run and make test need
#   scripts/setup.sh --clang  also clang 14 with its sanitizer and libFuzzer runtimes and LLVM's OpenMP, for
#                             make test-sanitize and make fuzz only
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libyaml-cpp-dev libcli11-dev libfmt-dev
  libeigen3-dev libsuitesparse-dev libopenblas-dev libspectra-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-matplotlib python3-meshio python3-numpy
  libopenmpi-dev openmpi-bin
)
if [ "${1:-}" = "--clang" ]; then
  packages+=(clang-14 libclang-rt-14-dev libomp-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing missing Debian packages: ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
