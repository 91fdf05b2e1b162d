add_library(mapping_core
  belief_backend.cc
  grid_belief.cc
  mapping_core.cc
  octomap_backend.cc
)
target_include_directories(mapping_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(mapping_core PUBLIC helm_common PRIVATE ${OCTOMAP_LIBRARIES} helm_warnings)
target_include_directories(mapping_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

add_library(mapping_service mapping_service.cc)
target_link_libraries(mapping_service PUBLIC mapping_core helm_rpc PRIVATE helm_warnings)
add_executable(helm-mapping main.cc)
target_link_libraries(helm-mapping PRIVATE mapping_service helm_warnings)

helm_add_test(mapping_test
  SOURCES grid_belief_test.cc octomap_backend_test.cc
  LIBS mapping_core simulation_core)
