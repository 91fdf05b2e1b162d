add_library(helm_common
  grid.cc
  png_io.cc
  pyfloat.cc
  raster.cc
  utf8.cc
)
target_include_directories(helm_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(helm_common
  PUBLIC absl::status absl::statusor absl::strings
  PRIVATE PNG::PNG helm_warnings)

helm_add_test(common_test
  SOURCES pyfloat_test.cc grid_test.cc png_io_test.cc raster_test.cc utf8_test.cc session_map_test.cc
  LIBS helm_common)
add_subdirectory(rpc)
