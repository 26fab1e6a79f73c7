#!/usr/bin/env bash
# One entry point for people and CI.
#   scripts/dev.sh setup   system packages, .venv/, pip installs (idempotent, fast on re-run)
#   scripts/dev.sh demo    setup, then the main job on the bundled samples
#   scripts/dev.sh test    setup, then the whole test suite
# Works on a fresh Debian 12 as root with Python 3.11, git and a compiler.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# Debian packages the suite needs: venv support, Mesa's EGL and llvmpipe for
# headless GL, Xvfb for the interactive-window test, Chromium to render the
# conformance report headless (conformance/tests/test_conform_report.py).
# Node.js for the Khronos glTF validator is installed further down, when missing.
APT_PACKAGES=(python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 xvfb xauth chromium strace)
# The C++ consumer (tools/cpp): a compiler and CMake, tinygltf, nlohmann-json, stb_image, tinyexr.
APT_PACKAGES+=(g++ cmake libtinygltf-dev nlohmann-json3-dev libstb-dev libtinyexr-dev)
VENV=.venv
STAMP="$VENV/.burnish-setup"

log() { printf '[burnish setup] %s\n' "$*" >&2; }

pick_python() {
  local candidate
  for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 &&
       "$candidate" -c 'import sys; raise SystemExit(sys.version_info < (3, 11))' 2>/dev/null; then
      echo "$candidate"; return 0
    fi
  done
  log "Python 3.11 or newer is required (apt-get install python3)"; return 1
}

apt_install_missing() {
  local missing=() pkg
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" != 0 ]; then
    log "missing Debian packages: ${missing[*]} (run as root, or install them yourself)"; return 1
  fi
  log "installing Debian packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

setup() {
  if command -v dpkg-query >/dev/null 2>&1; then apt_install_missing "${APT_PACKAGES[@]}"; fi

  # --- Node tools (tools/node: Khronos glTF validator, MikkTSpace via glTF-Transform) --------
  # Debian's nodejs and npm when node is missing; `npm ci` only when package-lock.json changed
  # (a stamp inside node_modules holds the lock file's hash, so a deleted node_modules reinstalls).
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    if command -v dpkg-query >/dev/null 2>&1; then apt_install_missing nodejs npm; fi
  fi
  local node_lock=tools/node/package-lock.json node_stamp=tools/node/node_modules/.burnish-npm-ci
  local node_want; node_want=$(sha256sum "$node_lock" | cut -d' ' -f1)
  if [ ! -f "$node_stamp" ] || [ "$(cat "$node_stamp")" != "$node_want" ]; then
    log "installing the Node tools into tools/node/node_modules (npm ci)"
    npm ci --prefix tools/node --no-audit --no-fund --loglevel=error >/dev/null
    echo "$node_want" > "$node_stamp"
  fi
  # --- end of Node tools ---------------------------------------------------------------------

  local python; python=$(pick_python)
  local want; want=$(cat pyproject.toml scripts/constraints.txt | sha256sum | cut -d' ' -f1)
  if [ -x "$VENV/bin/burnish" ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ]; then
    return 0
  fi
  if [ ! -x "$VENV/bin/python" ]; then
    log "creating $VENV with $python"
    "$python" -m venv "$VENV"
  fi
  log "upgrading pip in $VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
  log "installing burnish (editable) and its dependencies into $VENV"
  # setuptools tells every editable install to beware of folders named like the package; here
  # the folders are the package (package-dir in pyproject.toml), so that note is left out.
  PYTHONWARNINGS="ignore:Editable installation" "$VENV/bin/python" -m pip install -q \
      --disable-pip-version-check -c scripts/constraints.txt -e ".[dev]"
  log "ready: $VENV/bin/burnish --help"
  echo "$want" > "$STAMP"
}

# The C++ consumer: a Release build with its ctest suite (vectors in float and double, math,
# loader; the benchmark label is left out), then an AddressSanitizer + UBSan build of the loader
# test, which loads every sample and refuses every invalid one. Build folders are under build/
# (gitignored) and are reused, so a re-run only rebuilds what changed.
cpp_tests() {
  local jobs; jobs=$(nproc 2>/dev/null || echo 2)
  log "C++ consumer: build and ctest (build/cpp), sanitizer run (build/cpp-asan)"
  cmake -S tools/cpp -B build/cpp -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build/cpp -j "$jobs" >/dev/null
  ctest --test-dir build/cpp -LE benchmark --output-on-failure
  cmake -S tools/cpp -B build/cpp-asan -DBURNISH_SANITIZE=ON >/dev/null
  cmake --build build/cpp-asan -j "$jobs" --target test_loader >/dev/null
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      build/cpp-asan/test_loader . >build/cpp-asan/test_loader.log 2>&1; then
    cat build/cpp-asan/test_loader.log >&2
    log "C++ consumer: the sanitizer run failed (log above, also in build/cpp-asan/test_loader.log)"
    return 1
  fi
  log "C++ consumer: sanitizer run clean ($(tail -1 build/cpp-asan/test_loader.log))"
}

case "${1:-}" in
  setup) setup ;;
  demo)
    setup
    # The main job on the bundled samples: validate every asset (glTF and the USD twins),
    # render every sample view with the paper's naive baseline next to the spec's MDF
    # deformation, and run the conformance suite on the reference viewer by the implementer's
    # route (render, then check). The viewer claims every level (punctual, environment, USD, and
    # distance: minified scratch maps against footprint averages) and the demo fails if it misses
    # one; the report is out/conformance/index.html.
    "$VENV/bin/burnish" validate samples/*.gltf samples/*.glb samples/usd/*.usdc
    "$VENV/bin/burnish" samples render --out out/gallery
    "$VENV/bin/burnish" conform render -o out/conformance/renders
    "$VENV/bin/burnish" conform check out/conformance/renders --level punctual --level environment \
        --level usd --level distance --report out/conformance
    ;;
  test)
    setup
    shift
    cpp_tests
    # -n 2: the suite is CPU-bound and CI has two cores.
    # --durations: the slowest tests, to keep the suite inside its 20-minute CI budget.
    "$VENV/bin/python" -m pytest -n 2 -q --durations=15 "$@"
    # The whole suite (no arguments): rerun the reproducibility checks (vectors, samples and
    # their USD twins, references) as a CPU without this one's SIMD kernels would run them.
    if [ $# -eq 0 ]; then "$VENV/bin/python" -m burnish.tools.reproducibility -n 2; fi
    ;;
  *)
    echo "usage: scripts/dev.sh setup|demo|test [pytest args]" >&2; exit 2 ;;
esac
