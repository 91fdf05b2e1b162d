add_library(helm_bench_lib helm_bench/bench.cc helm_bench/preference_meter.cc
  helm_bench/reentry_bound.cc)
target_include_directories(helm_bench_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(helm_bench_lib PUBLIC mission_core Threads::Threads PRIVATE helm_warnings)

add_executable(helm-bench helm_bench/main.cc)
target_link_libraries(helm-bench PRIVATE helm_bench_lib spdlog::spdlog helm_warnings)

helm_add_test(helm_bench_test
  SOURCES helm_bench/bench_test.cc
  LIBS helm_bench_lib)
target_compile_definitions(helm_bench_test PRIVATE
  HELM_TEMPLATE_DIR="${PROJECT_SOURCE_DIR}/services/prompt/templates")

add_executable(helm-episode helm_episode/main.cc)
target_link_libraries(helm-episode PRIVATE mission_core helm_warnings)

add_executable(helm-all helm_all/main.cc)
target_link_libraries(helm-all PRIVATE mission_service simulation_service mapping_service graph_service
                      prompt_service llm_service
                      helm_warnings)

add_executable(helm-mission-bench mission_bench/main.cc)
target_link_libraries(helm-mission-bench PRIVATE mission_service simulation_service mapping_service
                      graph_service helm_warnings)

helm_add_test(reentry_bound_test
  SOURCES helm_bench/reentry_bound_test.cc
  LIBS helm_bench_lib)
