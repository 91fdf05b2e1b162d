# One library with the generated C++ messages and gRPC stubs of proto/helm/v1, and the Python stubs
# generated into the client package (clients/python/helm_client/gen, not tracked).
set(HELM_PROTOS
  helm/v1/types.proto
  helm/v1/simulation.proto
  helm/v1/mapping.proto
  helm/v1/graph.proto
  helm/v1/prompt.proto
  helm/v1/llm_gateway.proto
  helm/v1/mission.proto
)
add_library(helm_proto ${HELM_PROTOS})
target_link_libraries(helm_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(helm_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
protobuf_generate(TARGET helm_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET helm_proto LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

set(HELM_PY_GEN ${PROJECT_SOURCE_DIR}/clients/python/helm_client/gen)
set(HELM_PY_STAMP ${CMAKE_CURRENT_BINARY_DIR}/python_stubs.stamp)
set(HELM_PROTO_PATHS)
foreach(p ${HELM_PROTOS})
  list(APPEND HELM_PROTO_PATHS ${CMAKE_CURRENT_SOURCE_DIR}/${p})
endforeach()
add_custom_command(
  OUTPUT ${HELM_PY_STAMP}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HELM_PY_GEN}
  COMMAND ${HELM_PYTHON} -m grpc_tools.protoc -I ${CMAKE_CURRENT_SOURCE_DIR}
          --python_out=${HELM_PY_GEN} --grpc_python_out=${HELM_PY_GEN} ${HELM_PROTOS}
  COMMAND ${CMAKE_COMMAND} -E touch ${HELM_PY_STAMP}
  DEPENDS ${HELM_PROTO_PATHS}
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Python stubs for helm.v1 -> clients/python/helm_client/gen"
  VERBATIM)
add_custom_target(helm_python_stubs ALL DEPENDS ${HELM_PY_STAMP})
