#!/usr/bin/env bash
# HELM-Explore developer entry point.
#   ./run.sh deps           install the Debian packages the build and tests need (no-op when present)
#   ./run.sh build          deps + configure + build (Release) into build/, binaries in build/bin/
#   ./run.sh test           deps + build + all tests (ctest)
#   ./run.sh bench [DIR]    deps + build + benchmark: DIR of DARE maps, or 10 generated dungeons
#   ./run.sh up             deps + build + start the services in the background on loopback
#                           (pids, logs: run/)
#   ./run.sh down           stop them (the mission service first; SIGTERM, then SIGKILL after 10 s)
#   ./run.sh episode        deps + build + one in-process episode on a generated dungeon, with its
#                           picture
#   ./run.sh demo           deps + build + up + a mission with a preference through the Python
#                           client, live progress, a preference change halfway, figures, down
# deps and build are quick no-ops when nothing is missing or changed.
set -euo pipefail
cd "$(dirname "$0")"

BUILD_DIR=${HELM_BUILD_DIR:-build}
JOBS=${HELM_JOBS:-2}
PACKAGES=(g++ cmake ninja-build pkg-config python3 libpng-dev zlib1g-dev libabsl-dev libgtest-dev libgmock-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libspdlog-dev libyaml-cpp-dev
  prometheus-cpp-dev liboctomap-dev libcurl4-openssl-dev nlohmann-json3-dev grpc-proto python3-grpcio python3-grpc-tools python3-protobuf python3-pytest curl docker-compose)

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

RUN_DIR=run
# name:binary:port, in start order (the mission last: it needs the others).
SERVICES=(simulation:helm-simulation:50052 mapping:helm-mapping:50053 graph:helm-graph:50054
  prompt:helm-prompt:50055 llm_gateway:helm-llm-gateway:50056 mission:helm-mission:50051)
PY=/usr/bin/python3

# Whether the service's process from our pid file is alive. One that is alive but does not answer
# is starting or shutting down: wait (up to 10 s) until it serves or exits. 0 = it serves,
# 1 = no such process (start it), 2 = alive and still not serving.
running_state() {
  local name=$1 port=$2 f="$RUN_DIR/$1.pid"
  [ -f "$f" ] || return 1
  local pid
  pid=$(cat "$f")
  for _ in $(seq 1 20); do
    kill -0 "$pid" 2>/dev/null || { rm -f "$f"; return 1; }
    "$PY" tools/healthcheck.py "127.0.0.1:$port" >/dev/null 2>&1 && return 0
    sleep 0.5
  done
  return 2
}

up() {
  mkdir -p "$RUN_DIR"
  local addresses=() started=()
  for entry in "${SERVICES[@]}"; do
    IFS=: read -r name bin port <<<"$entry"
    local state=0
    running_state "$name" "$port" || state=$?
    if [ "$state" -eq 0 ]; then
      log "$name already running (pid $(cat "$RUN_DIR/$name.pid"))"
    elif [ "$state" -eq 2 ]; then
      log "$name (pid $(cat "$RUN_DIR/$name.pid")) is alive but not serving on port $port after 10 s; see $RUN_DIR/$name.log, or ./run.sh down and up again"
      [ ${#started[@]} -gt 0 ] && stop_services "${started[@]}"
      return 1
    else
      local extra=()
      [ "$name" = simulation ] && [ -d ../shared/maps/dare_train ] && extra=(--maps_dir ../shared/maps/dare_train)
      [ "$name" = mission ] && extra=(--state_dir "$RUN_DIR/state")
      "$BUILD_DIR/bin/$bin" --port "$port" "${extra[@]}" >"$RUN_DIR/$name.log" 2>&1 &
      echo $! >"$RUN_DIR/$name.pid"
      started+=("$name")
      log "$name started (pid $!, port $port, log $RUN_DIR/$name.log)"
    fi
    addresses+=("127.0.0.1:$port")
  done
  if ! "$PY" tools/healthcheck.py --wait 20 "${addresses[@]}"; then
    # Only what this call started: services already running (and their missions) stay.
    log "services did not become healthy; see $RUN_DIR/*.log; stopping what this call started: ${started[*]:-none}"
    [ ${#started[@]} -gt 0 ] && stop_services "${started[@]}"
    return 1
  fi
  log "all services healthy: ${addresses[*]}"
}

# SIGTERM to the given services, then wait for them to exit (SIGKILL after 10 s).
stop_services() {
  local pids=()
  for name in "$@"; do
    local f="$RUN_DIR/$name.pid"
    [ -f "$f" ] || continue
    local pid
    pid=$(cat "$f")
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" && pids+=("$pid")
    fi
    rm -f "$f"
  done
  for _ in $(seq 1 100); do
    local alive=()
    for pid in "${pids[@]}"; do kill -0 "$pid" 2>/dev/null && alive+=("$pid"); done
    [ ${#alive[@]} -eq 0 ] && return 0
    sleep 0.1
  done
  log "forcing: ${pids[*]}"
  kill -KILL "${pids[@]}" 2>/dev/null || true
}

# The mission service first: it stops its missions and keeps their records while the services
# they use still answer; then the others.
down() {
  stop_services mission
  stop_services simulation mapping graph prompt llm_gateway
  log "services stopped"
}

episode_demo() {
  mkdir -p out/demo
  log "one tare_local episode on a generated dungeon (seed 7), in-process"
  "$BUILD_DIR/bin/helm-episode" --generate 7 --planner tare_local --every 10 \
    --render out/demo/episode.png
}

demo() {
  mkdir -p out/demo
  up
  local rc=0
  demo_mission || rc=$?
  down
  return "$rc"
}

demo_mission() {
  local client="$PY clients/python/helm_mission.py"
  local id
  # The compiled planner: the preference, compiled into regions, steers every decision.
  id=$($client start --generate 7 --planner compiled --step-interval-ms 100 \
    --preference "explore the bottom-left corner first")
  log "mission $id started on dungeon seed 7 (planner compiled) with the preference 'explore the bottom-left corner first'"
  $client watch "$id" --every 5 &
  local watcher=$!
  # After step 15 (the paper's experiment), turn it to the other corner.
  $PY clients/python/set_preference.py "$id" "now explore the bottom-right corner first" \
    --after-step 15 || true
  wait "$watcher" || true
  $client report "$id" --out out/demo/mission.png
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
  deps) deps ;;
  build) deps && build ;;
  test) deps && build && run_tests ;;
  bench) deps && build && bench "$@" ;;
  up) deps && build && up ;;
  down) down ;;
  episode) deps && build && episode_demo ;;
  demo) deps && build && demo ;;
  *)
    # The header comment: every command.
    sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'
    [ -z "$cmd" ] || { echo "unknown command: $cmd" >&2; exit 2; }
    ;;
esac
