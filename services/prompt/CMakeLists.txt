add_library(prompt_core prompt_core.cc)
target_include_directories(prompt_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(prompt_core PUBLIC helm_common preference_core absl::str_format
  PRIVATE helm_warnings)

# Its pieces' proto conversions, for the adapters (prompt, llm_gateway, mission).
add_library(prompt_proto prompt_proto.cc)
target_link_libraries(prompt_proto PUBLIC prompt_core helm_proto helm_rpc PRIVATE helm_warnings)

add_library(prompt_service prompt_service.cc)
target_link_libraries(prompt_service PUBLIC prompt_core prompt_proto helm_rpc preference_proto
  PRIVATE helm_warnings)
add_executable(helm-prompt main.cc)
target_link_libraries(helm-prompt PRIVATE prompt_service helm_warnings)

helm_add_test(prompt_test
  SOURCES prompt_core_test.cc
  LIBS prompt_core)
target_compile_definitions(prompt_test PRIVATE
  HELM_TEMPLATE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/templates")
