# The plan's flatbuffers schema. flatc generates plan_generated.h (with the
# object API) into the build tree; wren_schema exposes it together with the
# verifying reader plan_reader.h that compiler and runtime share.
set(WREN_SCHEMA_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(WREN_PLAN_HEADER ${WREN_SCHEMA_GEN_DIR}/wren/schema/plan_generated.h)
add_custom_command(
  OUTPUT ${WREN_PLAN_HEADER}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${WREN_SCHEMA_GEN_DIR}/wren/schema
  COMMAND flatbuffers::flatc --cpp --gen-object-api --scoped-enums --filename-suffix _generated
          -o ${WREN_SCHEMA_GEN_DIR}/wren/schema ${CMAKE_CURRENT_SOURCE_DIR}/plan.fbs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plan.fbs flatbuffers::flatc
  COMMENT "flatc: generating plan_generated.h"
  VERBATIM)
add_custom_target(wren_schema_generate DEPENDS ${WREN_PLAN_HEADER})

add_library(wren_schema INTERFACE)
add_dependencies(wren_schema wren_schema_generate)
target_include_directories(wren_schema INTERFACE include ${WREN_SCHEMA_GEN_DIR})
target_link_libraries(wren_schema INTERFACE flatbuffers::flatbuffers wren_base wren_kernels)
