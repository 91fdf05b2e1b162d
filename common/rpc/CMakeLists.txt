# The gRPC edge shared by all services: status translation, server bootstrap (reflection, health,
# metrics, signals, logging) and configuration. Service cores never link this.
add_library(helm_rpc
  ../config.cc
  convert.cc
  server.cc
  service_main.cc
  status.cc
)
target_include_directories(helm_rpc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(helm_rpc
  PUBLIC helm_common helm_proto gRPC::grpc++ gRPC::grpc++_reflection prometheus-cpp::pull spdlog::spdlog
         absl::status absl::statusor
  PRIVATE yaml-cpp helm_warnings)

helm_add_test(config_test
  SOURCES ../config_test.cc
  LIBS helm_rpc)

helm_add_test(status_test
  SOURCES status_test.cc
  LIBS helm_rpc)
