#!/usr/bin/env bash
# Install the Debian packages the project needs, only those missing (idempotent, no network when all present).
set -euo pipefail
packages=(openfoam openmpi-bin libopenmpi-dev libhdf5-dev cmake ninja-build g++ make
          libgtest-dev libtomlplusplus-dev nlohmann-json3-dev python3-venv pkg-config)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
