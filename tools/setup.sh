#!/usr/bin/env bash
# Installs everything freeswing needs on a fresh Debian 12/13 machine (as root), builds it, then
#   setup.sh demo   runs the main job on the built-in reference scenario (./freeswing-demo)
#   setup.sh test   runs the default (fast) test tier (GoogleTest under ctest, then pytest)
#   setup.sh test-slow  runs the slow tier (full packaged scenarios)
#   setup.sh test-sanitize  the C++ default tier under AddressSanitizer + UBSan (tools/sanitize.sh)
# .ci/run runs test, test-slow and test-sanitize.
#   setup.sh        only installs
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-install}

export DEBIAN_FRONTEND=noninteractive
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
APT_PKGS="build-essential git python3 python3-dev python3-venv python3-pip
  libeigen3-dev liborocos-kdl-dev libompl-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev liburdfdom-dev libgtest-dev libyaml-cpp-dev libssl-dev libfcl-dev libassimp-dev chromium chromium-driver"
missing=$(dpkg-query -W -f='${Package} ${Status}\n' $APT_PKGS 2>/dev/null | grep -v "install ok installed" | cut -d' ' -f1 || true)
# dpkg-query prints nothing for unknown packages: compare counts too.
known=$(dpkg-query -W -f='${Package}\n' $APT_PKGS 2>/dev/null | wc -l || true)
if [ -n "$missing" ] || [ "$known" -lt "$(echo $APT_PKGS | wc -w)" ]; then
  echo "== apt: installing system packages"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends $APT_PKGS >/dev/null
fi

# A Python we may install into: the active one unless it is Debian's externally managed
# system Python, in which case a project venv (.venv).
PY=${PYTHON:-python3}
if $PY -c 'import sys, sysconfig, os; sys.exit(0 if sys.prefix != sys.base_prefix or not os.path.exists(os.path.join(sysconfig.get_paths()["stdlib"], "EXTERNALLY-MANAGED")) else 1)'; then
  :
else
  [ -x .venv/bin/python ] || python3 -m venv .venv
  PY=$PWD/.venv/bin/python
fi
BIN=$(dirname "$($PY -c 'import sys; print(sys.executable)')")
export PATH="$BIN:$PATH"

echo "== pip: build tools and Python dependencies"
$PY -m pip install -q --disable-pip-version-check "scikit-build-core>=0.8" "pybind11>=2.11" \
  "pybind11-stubgen>=2.5" mypy "cmake>=3.18" ninja numpy matplotlib scipy PyYAML pandas pyarrow "dask[distributed]" "plotly>=5.19" \
  pytest pytest-xdist pin example-robot-data "selenium>=4.11" Pillow vtk "eaik>=1.2" "toppra>=0.6" \
  "casadi>=3.6"
echo "== build and install freeswing (C++ core, apps, tests, Python module)"
$PY -m pip install -q --disable-pip-version-check --no-build-isolation \
  -Cbuild-dir=build/pip -Ccmake.define.FREESWING_BUILD_TESTS=ON .

case "$what" in
  demo)
    freeswing demo ;;
  test)
    echo "== ctest (C++)"
    ctest --test-dir build/pip --output-on-failure -j2 -LE slow
    echo "== pytest (Python)"
    # Run from tests/ so that `import freeswing` is the installed package, not the source tree.
    # Two worker processes (pytest-xdist), one per core: the tier's ~165 s of CPU in ~92 s (ctest: ~11 s).
    $PY -m pytest -q -p no:cacheprovider -n 2 tests/python ;;
  test-slow)
    echo "== ctest (C++, slow tier)"
    ctest --test-dir build/pip --output-on-failure -L slow
    echo "== pytest (Python, slow tier)"
    $PY -m pytest -q -p no:cacheprovider -m slow tests/python ;;
  test-sanitize)
    echo "== ctest (C++, AddressSanitizer + UndefinedBehaviorSanitizer)"
    bash tools/sanitize.sh ;;
  install) ;;
  *) echo "usage: tools/setup.sh [demo|test|test-slow|test-sanitize]" >&2; exit 2 ;;
esac
