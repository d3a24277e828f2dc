#!/usr/bin/env bash
# Installs the Debian 12 packages fjm-ailc builds and runs with. Idempotent: packages already
# installed are not fetched again (apt-get is only called when something is missing).
# Usage: deploy/install-deps.sh [extra-package ...]
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config git ca-certificates
  libeigen3-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libsqlite3-dev libsqlitecpp-dev sqlite3
  libfastrtps-dev fastddsgen
  libssl-dev openssl
  cyclonedds-dev cyclonedds-tools
  googletest libgmock-dev libgtest-dev libbenchmark-dev
  gnuplot-nox python3
  "$@"
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
