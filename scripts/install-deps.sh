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

# The pinned PyPI tooling goes into one virtual environment per CPython:
#   .venv     3.11  requirements.txt        build, tests, bpy 4.5, auditwheel
#   .venv313  3.13  requirements-py313.txt  the cp313 wheel (Blender 5.x), bpy 5.2
#   .venv310  3.10  requirements-py310.txt  the cp310 module of the legacy zip
# Debian 12 has only CPython 3.11; 3.13 and 3.10 are found, in this order, in
# ECMAPS_PYTHON313 / ECMAPS_PYTHON310 (a path), as python3.13 / python3.10 on
# PATH, or among pyenv's versions ($PYENV_ROOT or ~/.pyenv).
is_version() {  # is_version INTERPRETER X.Y: it runs and is CPython X.Y
  "$1" -c "import sys, platform; sys.exit(not (platform.python_implementation() == 'CPython' and
    '%d.%d' % sys.version_info[:2] == '$2'))" 2>/dev/null
}
find_python() {  # find_python X.Y VARIABLE: prints the interpreter's path or fails
  local want=$1 var=$2 c
  if [ -n "${!var:-}" ]; then
    is_version "${!var}" "$want" && { echo "${!var}"; return; }
    echo "install-deps: $var=${!var} is not CPython $want" >&2
    return 1
  fi
  for c in "$(command -v "python$want" || true)" \
           "${PYENV_ROOT:-$HOME/.pyenv}"/versions/"$want".*/bin/"python$want"; do
    [ -n "$c" ] && [ -x "$c" ] && is_version "$c" "$want" && { echo "$c"; return; }
  done
  echo "install-deps: no CPython $want found: install one (e.g. pyenv install $want) or set $var" >&2
  return 1
}
make_venv() {  # make_venv DIR INTERPRETER REQUIREMENTS
  local dir=$1 py=$2 req=$3
  if [ ! -x "$dir/bin/python" ]; then
    "$py" -m venv "$dir"
  fi
  local stamp=$dir/.requirements.sha256 want
  want=$(sha256sum "$req" | cut -d' ' -f1)
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
    echo "install-deps: $dir <- $req"
    "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    echo "$want" > "$stamp"
  fi
}

# .venv from the machine's default python3 (CPython 3.11, Blender 3.4's and 4.5's).
PY=${ECMAPS_PYTHON:-python3}
if ! is_version "$PY" 3.11; then
  echo "install-deps: $PY is not CPython 3.11; set ECMAPS_PYTHON to a 3.11 interpreter" >&2
  exit 1
fi
make_venv .venv "$PY" requirements.txt
PY313=$(find_python 3.13 ECMAPS_PYTHON313)
PY310=$(find_python 3.10 ECMAPS_PYTHON310)
make_venv .venv313 "$PY313" requirements-py313.txt
make_venv .venv310 "$PY310" requirements-py310.txt
