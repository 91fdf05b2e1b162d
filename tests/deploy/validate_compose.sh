#!/usr/bin/env bash
# Static checks of the deployment files (no Docker engine needed):
#   - docker-compose.yml parses and validates (default profile and with every optional profile);
#   - the mission service keeps its records (HELM_STATE_DIR) in the named volume mission-state;
#   - deploy/docker/Dockerfile is multi-stage (two FROM lines) and runs as a non-root USER;
#   - deploy/prometheus/prometheus.yml names all six metrics endpoints.
# Exits 0 when all pass, 1 otherwise.
set -uo pipefail
cd "$(dirname "$0")/../.."

fail=0
check() {  # check NAME COMMAND...
  local name=$1
  shift
  if "$@"; then
    echo "ok: $name"
  else
    echo "FAIL: $name"
    fail=1
  fi
}

if ! command -v docker-compose >/dev/null 2>&1; then
  echo "FAIL: docker-compose is not installed (apt-get install -y docker-compose)"
  exit 1
fi

# Validate independently of the caller's shell: no LLM variables, no stray project .env file.
env_file=$(mktemp)
trap 'rm -f "$env_file"' EXIT
compose() {
  env -u HELM_LLM_API_KEY -u HELM_LLM_BACKEND -u HELM_LLM_BASE_URL -u HELM_LLM_MODEL \
    docker-compose --env-file "$env_file" -f docker-compose.yml "$@"
}

check "docker-compose config -q" compose config -q
check "docker-compose config -q (profiles local-llm, monitoring)" \
  compose --profile local-llm --profile monitoring config -q
check "deploy/llm.env.example works as --env-file" \
  docker-compose --env-file deploy/llm.env.example -f docker-compose.yml config -q

# The resolved file goes straight into the parser, never to the terminal (it holds the resolved
# environment).
mission_state_in_volume() {
  compose config | /usr/bin/python3 -c '
import sys, yaml
config = yaml.safe_load(sys.stdin)
mission = config["services"]["mission"]
state_dir = mission.get("environment", {}).get("HELM_STATE_DIR")
mounts = [v.rsplit(":rw", 1)[0] for v in mission.get("volumes", [])]
sys.exit(0 if state_dir and "mission-state" in (config.get("volumes") or {})
         and f"mission-state:{state_dir}" in mounts else 1)'
}
check "mission: HELM_STATE_DIR is the named volume mission-state" mission_state_in_volume

dockerfile=deploy/docker/Dockerfile
from_count=$(grep -cE '^[[:space:]]*FROM[[:space:]]' "$dockerfile" || true)
check "Dockerfile has two FROM lines (found $from_count)" test "$from_count" -eq 2
last_user=$(grep -E '^[[:space:]]*USER[[:space:]]' "$dockerfile" | tail -n 1 | awk '{print $2}')
check "Dockerfile final USER is non-root ('${last_user}')" \
  bash -c '[ -n "$1" ] && ! [[ "$1" =~ ^(root|0)(:.*)?$ ]]' _ "$last_user"

prom=deploy/prometheus/prometheus.yml
for target in mission:9101 simulation:9102 mapping:9103 graph:9104 prompt:9105 llm-gateway:9106; do
  check "prometheus scrapes $target" grep -q "\"$target\"" "$prom"
done

if [ "$fail" -ne 0 ]; then
  echo "deploy validation FAILED"
  exit 1
fi
echo "deploy validation passed"
