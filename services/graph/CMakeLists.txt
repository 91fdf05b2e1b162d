add_library(graph_core
  exploration_graph.cc
  geometry.cc
  node_store.cc
  shortest_path.cc
  sparse_graph.cc
)
target_include_directories(graph_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(graph_core PUBLIC helm_common PRIVATE helm_warnings)

# Planners: chosen by name, they read the exploration graph (and, for `optimal`, the ground truth).
add_library(graph_planner
  planner/compiled.cc
  planner/frontier_planners.cc
  planner/optimal.cc
  planner/planner.cc
  planner/tare_local.cc
  planner/tsp.cc
  planner/viewpoint_sampler.cc
)
target_include_directories(graph_planner PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(graph_planner PUBLIC graph_core preference_core absl::str_format
  PRIVATE helm_warnings)

helm_add_test(graph_test
  SOURCES geometry_test.cc exploration_graph_test.cc shortest_path_test.cc sparse_graph_test.cc
          planner/tsp_test.cc planner/viewpoint_sampler_test.cc
  LIBS graph_planner)

add_library(graph_service_core graph_core.cc)
target_include_directories(graph_service_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(graph_service_core PUBLIC graph_planner PRIVATE helm_warnings)

add_library(graph_service graph_service.cc)
target_link_libraries(graph_service PUBLIC graph_service_core helm_rpc preference_proto
  PRIVATE helm_warnings)
add_executable(helm-graph main.cc)
target_link_libraries(helm-graph PRIVATE graph_service helm_warnings)
