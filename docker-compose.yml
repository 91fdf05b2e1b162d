# HELM-Explore: the six gRPC services, one per container, from one image.
#   docker-compose build
#   docker-compose up -d
#   docker-compose --env-file deploy/llm.env up -d        # LLM settings from a git-ignored file
#   docker-compose --profile local-llm up -d              # plus a local OpenAI-compatible server
#   docker-compose --profile monitoring up -d             # plus Prometheus on 127.0.0.1:9090
# See deploy/README.md. Every port is published on 127.0.0.1 only.
version: "3.8"

x-helm-service: &helm-service
  image: ${HELM_IMAGE:-helm-explore:local}
  build:
    context: .
    dockerfile: deploy/docker/Dockerfile
  init: true
  restart: unless-stopped
  stop_grace_period: 10s
  security_opt:
    - no-new-privileges:true

x-helm-healthcheck: &helm-healthcheck
  interval: 10s
  timeout: 3s
  retries: 3
  start_period: 10s

services:
  simulation:
    <<: *helm-service
    command: ["helm-simulation"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50052"
      HELM_METRICS_PORT: "9102"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
      HELM_MAPS_DIR: /data/maps
      HELM_MAPS_ONLY: "true"
    volumes:
      - ${HELM_MAPS_HOST_DIR:-../shared/maps}:/data/maps:ro
    ports:
      - "127.0.0.1:50052:50052"
      - "127.0.0.1:9102:9102"
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9102/metrics"]

  mapping:
    <<: *helm-service
    command: ["helm-mapping"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50053"
      HELM_METRICS_PORT: "9103"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
    ports:
      - "127.0.0.1:50053:50053"
      - "127.0.0.1:9103:9103"
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9103/metrics"]

  graph:
    <<: *helm-service
    command: ["helm-graph"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50054"
      HELM_METRICS_PORT: "9104"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
    ports:
      - "127.0.0.1:50054:50054"
      - "127.0.0.1:9104:9104"
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9104/metrics"]

  prompt:
    <<: *helm-service
    command: ["helm-prompt"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50055"
      HELM_METRICS_PORT: "9105"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
    ports:
      - "127.0.0.1:50055:50055"
      - "127.0.0.1:9105:9105"
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9105/metrics"]

  # Service name uses a hyphen: underscores are not valid in DNS host names.
  llm-gateway:
    <<: *helm-service
    command: ["helm-llm-gateway"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50056"
      HELM_METRICS_PORT: "9106"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
      # Taken from the shell, ./.env, or --env-file deploy/llm.env; never written in this file.
      HELM_BACKEND: ${HELM_LLM_BACKEND:-local}
      HELM_BASE_URL: ${HELM_LLM_BASE_URL:-}
      HELM_MODEL: ${HELM_LLM_MODEL:-}
      HELM_LLM_API_KEY: ${HELM_LLM_API_KEY:-}
    ports:
      - "127.0.0.1:50056:50056"
      - "127.0.0.1:9106:9106"
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9106/metrics"]

  mission:
    <<: *helm-service
    command: ["helm-mission"]
    environment:
      HELM_HOST: 0.0.0.0
      HELM_PORT: "50051"
      HELM_METRICS_PORT: "9101"
      HELM_LOG_LEVEL: ${HELM_LOG_LEVEL:-info}
      HELM_SIMULATION_ADDRESS: simulation:50052
      HELM_MAPPING_ADDRESS: mapping:50053
      HELM_GRAPH_ADDRESS: graph:50054
      HELM_PROMPT_ADDRESS: prompt:50055
      HELM_LLM_GATEWAY_ADDRESS: llm-gateway:50056
      # Mission records (figures, reports, pictures): kept in a named volume across restarts.
      HELM_STATE_DIR: /var/lib/helm/state
    volumes:
      - mission-state:/var/lib/helm/state
    ports:
      - "127.0.0.1:50051:50051"
      - "127.0.0.1:9101:9101"
    depends_on:
      simulation:
        condition: service_healthy
      mapping:
        condition: service_healthy
      graph:
        condition: service_healthy
      prompt:
        condition: service_healthy
      llm-gateway:
        condition: service_healthy
    healthcheck:
      <<: *helm-healthcheck
      test: ["CMD", "curl", "-fsS", "-o", "/dev/null", "http://127.0.0.1:9101/metrics"]

  # Optional OpenAI-compatible server (llama.cpp). Point the gateway at it with
  #   HELM_LLM_BACKEND=openai HELM_LLM_BASE_URL=http://local-llm:8080/v1
  # The gateway does not depend_on it, so the default stack starts without this profile.
  local-llm:
    image: ${HELM_LOCAL_LLM_IMAGE:-ghcr.io/ggerganov/llama.cpp:server}
    profiles: ["local-llm"]
    command: ["-m", "/models/${HELM_LOCAL_LLM_MODEL_FILE:-model.gguf}", "--host", "0.0.0.0", "--port", "8080"]
    volumes:
      - ${HELM_LOCAL_LLM_MODELS_DIR:-./models}:/models:ro
    ports:
      - "127.0.0.1:8080:8080"
    restart: unless-stopped

  # Optional Prometheus scraping the six metrics endpoints (deploy/prometheus/prometheus.yml).
  prometheus:
    image: ${HELM_PROMETHEUS_IMAGE:-prom/prometheus:latest}
    profiles: ["monitoring"]
    volumes:
      - ./deploy/prometheus/prometheus.yml:/etc/prometheus/prometheus.yml:ro
    ports:
      - "127.0.0.1:9090:9090"
    restart: unless-stopped

volumes:
  # The mission service's state_dir. `docker-compose down` keeps it; `down -v` deletes it.
  mission-state:
