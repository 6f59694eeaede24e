#!/usr/bin/env bash
# Installs what EC-MAPS needs on Debian 12 (as root): Debian packages first,
# then the pinned PyPI tooling into .venv. Does nothing when all is there.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  build-essential cmake git pkg-config
  python3 python3-dev python3-venv python3-pip
  python3-numpy python3-pytest             # numpy 1.24, as inside Blender 3.4
  libeigen3-dev libosd-dev libgtest-dev libbenchmark-dev libmeshoptimizer-dev
  clang libclang-rt-14-dev                 # libFuzzer and the sanitizers
  blender xvfb xauth xdotool               # Blender 3.4.1 for the add-on and the benchmark
)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: apt-get install ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q "${missing[@]}"
fi

# The virtual environment for the pinned PyPI tooling, made from the machine's
# default python3 (CPython 3.11, the interpreter of both Blenders).
PY=${ECMAPS_PYTHON:-python3}
if ! "$PY" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
  echo "install-deps: $PY is not CPython 3.11; set ECMAPS_PYTHON to a 3.11 interpreter" >&2
  exit 1
fi
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
stamp=.venv/.requirements.sha256
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
