add_library(llm_core answer.cc llm_core.cc openai_client.cc preference_answer.cc)
target_include_directories(llm_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(llm_core PUBLIC prompt_core preference_core helm_common PRIVATE CURL::libcurl nlohmann_json::nlohmann_json
  spdlog::spdlog helm_warnings)

add_library(llm_service llm_service.cc)
target_link_libraries(llm_service PUBLIC llm_core helm_rpc preference_proto prompt_proto
                      PRIVATE helm_warnings)
add_executable(helm-llm-gateway main.cc)
target_link_libraries(helm-llm-gateway PRIVATE llm_service helm_warnings)

helm_add_test(llm_test
  SOURCES llm_core_test.cc answer_test.cc breaker_test.cc openai_test.cc compile_preference_test.cc
  LIBS llm_core nlohmann_json::nlohmann_json)

helm_add_test(llm_service_test
  SOURCES llm_service_test.cc
  LIBS llm_service prompt_service)
