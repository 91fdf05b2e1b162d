# syntax=docker/dockerfile:1
# HELM-Explore image: all six gRPC services (plus helm-all, helm-bench, helm-episode) in one image.
# Build from the repository root:
#   docker build -f deploy/docker/Dockerfile -t helm-explore:local .
# BuildKit reads the ignore list from deploy/docker/Dockerfile.dockerignore.

########## build stage ##########
FROM debian:12-slim AS build

ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      g++ cmake ninja-build pkg-config \
      libpng-dev zlib1g-dev libabsl-dev \
      libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto \
      libspdlog-dev libyaml-cpp-dev prometheus-cpp-dev \
      libcurl4-openssl-dev nlohmann-json3-dev liboctomap-dev libeigen3-dev \
      python3 python3-grpc-tools \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . .

# Two jobs by default, as on the development machines; raise with --build-arg HELM_JOBS=N.
ARG HELM_JOBS=2
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHELM_BUILD_TESTS=OFF \
 && cmake --build build -j"${HELM_JOBS}" \
 && strip build/bin/helm-*

########## runtime stage ##########
FROM debian:12-slim

ARG DEBIAN_FRONTEND=noninteractive
# Shared libraries the binaries link against (found with ldd + dpkg -S on the built binaries),
# curl for the container health checks, ca-certificates for HTTPS to LLM endpoints.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libabsl20220623 libgrpc++1.51 libprotobuf32 \
      libspdlog1.10 libyaml-cpp0.7 \
      libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
      libpng16-16 zlib1g libcurl4 liboctomap1.9 \
      curl ca-certificates \
 && rm -rf /var/lib/apt/lists/*

RUN useradd --system --uid 10001 --user-group --home-dir /var/lib/helm --create-home \
      --shell /usr/sbin/nologin helm \
 && install -d -o helm -g helm -m 0750 /var/lib/helm/state
# /var/lib/helm/state: the mission records (HELM_STATE_DIR in docker-compose.yml). It exists in the
# image, owned by helm, so that a new named volume mounted there is writable by helm.

COPY --from=build /src/build/bin/helm-* /usr/local/bin/
# The prompt templates (the prompt service and helm-all read them at start).
COPY --from=build /src/services/prompt/templates/ /usr/share/helm/templates/

# Services listen on all interfaces inside a container (their own default is 127.0.0.1).
ENV HELM_HOST=0.0.0.0 \
    HELM_TEMPLATE_DIR=/usr/share/helm/templates

WORKDIR /var/lib/helm
USER helm

# gRPC: mission, simulation, mapping, graph, prompt, llm_gateway; then their Prometheus ports.
EXPOSE 50051-50056 9101-9106

CMD ["helm-all"]
