# Prometheus scrape configuration for the compose stack (docker-compose --profile monitoring).
# Targets are compose service names on the shared default network; metrics ports 9101..9106.
global:
  scrape_interval: 15s
  evaluation_interval: 15s

scrape_configs:
  - job_name: helm
    metrics_path: /metrics
    static_configs:
      - targets: ["mission:9101"]
        labels: {service: mission}
      - targets: ["simulation:9102"]
        labels: {service: simulation}
      - targets: ["mapping:9103"]
        labels: {service: mapping}
      - targets: ["graph:9104"]
        labels: {service: graph}
      - targets: ["prompt:9105"]
        labels: {service: prompt}
      - targets: ["llm-gateway:9106"]
        labels: {service: llm_gateway}
