# Cross-module and end-to-end tests. Unit tests sit beside their code.
helm_add_test(nearest_reference_test
  SOURCES nearest_reference_test.cc
  LIBS mission_core)

helm_add_test(services_test
  SOURCES services_test.cc
  LIBS simulation_service mapping_service graph_service mission_core)

helm_add_test(mapping_backends_test
  SOURCES mapping_backends_test.cc
  LIBS mission_core)

helm_add_test(process_restart_test
  SOURCES process_restart_test.cc
  LIBS mission_service simulation_service mapping_service)
if(HELM_BUILD_TESTS)
  target_compile_definitions(process_restart_test PRIVATE HELM_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  add_dependencies(process_restart_test helm-graph)
endif()

helm_add_test(mission_archive_test
  SOURCES mission_archive_test.cc
  LIBS mission_service)

helm_add_test(mission_grpc_test
  SOURCES mission_grpc_test.cc
  LIBS mission_service simulation_service mapping_service graph_service)

if(HELM_BUILD_TESTS)
  add_test(NAME deploy_compose_config
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deploy/validate_compose.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME python_clients
           COMMAND ${HELM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_clients PROPERTIES ENVIRONMENT "HELM_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
                       RUN_SERIAL TRUE)
  add_test(NAME helm_bench_cli
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/helm_bench_cli_test.sh ${CMAKE_BINARY_DIR}/bin)
endif()

helm_add_test(llm_mission_grpc_test
  SOURCES llm_mission_grpc_test.cc
  LIBS mission_service simulation_service mapping_service graph_service prompt_service llm_service
       nlohmann_json::nlohmann_json)
if(HELM_BUILD_TESTS)
  target_compile_definitions(llm_mission_grpc_test PRIVATE
    HELM_TEMPLATE_DIR="${PROJECT_SOURCE_DIR}/services/prompt/templates")
endif()

helm_add_test(compiled_planner_test
  SOURCES compiled_planner_test.cc
  LIBS helm_bench_lib)
if(HELM_BUILD_TESTS)
  target_compile_definitions(compiled_planner_test PRIVATE
    HELM_TEMPLATE_DIR="${PROJECT_SOURCE_DIR}/services/prompt/templates")
endif()
