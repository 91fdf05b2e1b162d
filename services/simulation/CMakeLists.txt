add_library(simulation_core
  dungeon_generator.cc
  lidar.cc
  simulation_core.cc
  world.cc
)
target_include_directories(simulation_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(simulation_core PUBLIC helm_common PRIVATE helm_warnings)

helm_add_test(simulation_test
  SOURCES dungeon_generator_test.cc lidar_test.cc simulation_core_test.cc world_test.cc
  LIBS simulation_core)

add_library(simulation_service simulation_service.cc)
target_link_libraries(simulation_service PUBLIC simulation_core helm_rpc PRIVATE helm_warnings)
add_executable(helm-simulation main.cc)
target_link_libraries(helm-simulation PRIVATE simulation_service helm_warnings)
