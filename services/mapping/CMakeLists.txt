add_library(mapping_core
  grid_belief.cc
)
target_include_directories(mapping_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(mapping_core PUBLIC helm_common simulation_core PRIVATE helm_warnings)

helm_add_test(mapping_test
  SOURCES grid_belief_test.cc
  LIBS mapping_core)
