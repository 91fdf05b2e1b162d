# Language preferences as structure, and the offline rule-based compiler. Pure C++ (no gRPC).
add_library(preference_core preference.cc)
target_include_directories(preference_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(preference_core PUBLIC helm_common absl::status absl::statusor absl::strings
  PRIVATE helm_warnings)

# Its proto conversions, for the adapters (graph, llm_gateway, mission); not for the cores.
add_library(preference_proto preference_proto.cc)
target_link_libraries(preference_proto PUBLIC preference_core helm_proto PRIVATE helm_warnings)

helm_add_test(preference_test
  SOURCES preference_test.cc preference_proto_test.cc
  LIBS preference_core preference_proto)

