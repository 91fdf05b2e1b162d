add_library(mission_core
  environment.cc
  episode.cc
  episode_render.cc
  inprocess_ports.cc
  llm_planner.cc
  mission_manager.cc
)
target_include_directories(mission_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(mission_core
  PUBLIC helm_common simulation_core mapping_core graph_core graph_planner graph_service_core
         prompt_core llm_core preference_core
  PRIVATE spdlog::spdlog helm_warnings)

helm_add_test(mission_test
  SOURCES environment_test.cc episode_test.cc episode_render_test.cc planner_test.cc
          mission_manager_test.cc llm_planner_test.cc
  LIBS mission_core nlohmann_json::nlohmann_json)
target_compile_definitions(mission_test PRIVATE
  HELM_TEMPLATE_DIR="${PROJECT_SOURCE_DIR}/services/prompt/templates")

add_library(mission_service grpc_ports.cc mission_archive.cc mission_metrics.cc mission_service.cc)
target_link_libraries(mission_service PUBLIC mission_core helm_rpc prompt_service llm_service preference_proto
  PRIVATE helm_warnings)
add_executable(helm-mission main.cc)
target_link_libraries(helm-mission PRIVATE mission_service helm_warnings)
