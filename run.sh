#!/usr/bin/env bash
# HELM-Explore developer entry point.
#   ./run.sh deps           install the Debian packages the build and tests need (no-op when present)
#   ./run.sh build          configure + build (Release) into build/, binaries in build/bin/
#   ./run.sh test           deps + build + all tests (ctest)
#   ./run.sh bench [DIR]    benchmark: DIR of DARE maps, or 10 generated dungeons when no DIR
#   ./run.sh demo           deps + build + one episode on a generated dungeon, figures + picture
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${HELM_BUILD_DIR:-build}
JOBS=${HELM_JOBS:-2}
PACKAGES=(g++ cmake ninja-build pkg-config python3 libpng-dev zlib1g-dev libabsl-dev libgtest-dev libgmock-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libspdlog-dev libyaml-cpp-dev
  prometheus-cpp-dev grpc-proto python3-grpcio python3-grpc-tools python3-protobuf python3-pytest curl docker-compose)

log() { printf '==> %s\n' "$*" >&2; }

deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    log "dependencies present"
    return 0
  fi
  log "installing: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
  fi
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

run_tests() {
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
}

bench() {
  if [ $# -gt 0 ] && [ -d "$1" ]; then
    local dir=$1
    shift
    "$BUILD_DIR/bin/helm-bench" --maps "$dir" --planner nearest,greedy,tare_local,optimal --jobs "$JOBS" "$@"
  else
    "$BUILD_DIR/bin/helm-bench" --generate 10 --seed 1 --planner nearest,greedy,tare_local,optimal \
      --jobs "$JOBS" "$@"
  fi
}

demo() {
  mkdir -p out/demo
  log "one tare_local episode on a generated dungeon (seed 7), in-process"
  "$BUILD_DIR/bin/helm-episode" --generate 7 --planner tare_local --every 10 \
    --render out/demo/episode.png
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
  deps) deps ;;
  build) deps && build ;;
  test) deps && build && run_tests ;;
  bench) deps && build && bench "$@" ;;
  demo) deps && build && demo ;;
  *)
    sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
    [ -z "$cmd" ] || { echo "unknown command: $cmd" >&2; exit 2; }
    ;;
esac
