# Wire types generated from fjm.idl at build time (no generated file is committed).
#
#   fjm_idl_types    STATIC  the C++ value types (fastddsgen: fjm.h), fastcdr only, headers in ${CMAKE_CURRENT_BINARY_DIR}/fastdds
#   fjm_idl_fastdds  STATIC  their Fast DDS type supports (fjmPubSubTypes), links fastrtps
#   fjm_idl_cyclone  STATIC  Cyclone DDS C types (idlc), headers in ${CMAKE_CURRENT_BINARY_DIR}/cyclone,
#                            only when Cyclone DDS is installed (for a foreign-vendor monitor)
#
# Both generators emit "fjm.h": each goes into its own directory so that a target linking one of
# the libraries can never pick up the other vendor's header.

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(FJM_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/fjm.idl)
set(FJM_FASTDDS_DIR ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(FJM_FASTDDS_GENERATED
  ${FJM_FASTDDS_DIR}/fjm.h
  ${FJM_FASTDDS_DIR}/fjm.cxx
  ${FJM_FASTDDS_DIR}/fjmPubSubTypes.h
  ${FJM_FASTDDS_DIR}/fjmPubSubTypes.cxx)

# -replace: without it fastddsgen keeps existing files and a changed IDL leaves stale code.
# No -typeobject: Cyclone DDS 0.10 drops endpoints that announce Fast DDS type information.
# fastddsgen refuses to write into a directory that does not exist, hence the make_directory.
add_custom_command(
  OUTPUT ${FJM_FASTDDS_GENERATED}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FJM_FASTDDS_DIR}
  COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${FJM_FASTDDS_DIR} ${FJM_IDL_FILE}
  DEPENDS ${FJM_IDL_FILE}
  COMMENT "fastddsgen: generating Fast DDS types from fjm.idl"
  VERBATIM)
# One target owns the generation: with the outputs only listed as sources of the two libraries,
# a parallel make ran fastddsgen for both at once (-replace rewrites every file) and one failed
# with "No rule to make target 'idl/fastdds/fjmPubSubTypes.cxx'" (seen with -j2 on a fresh tree).
add_custom_target(fjm_idl_generate DEPENDS ${FJM_FASTDDS_GENERATED})

# fjm_idl_types: the wire types as plain C++ value classes (fjm.h / fjm.cxx): serialisation with
# fastcdr, and fastrtps' header-only fixed_string; no DDS entity, no libfastrtps. The service
# logic (common/protocol, common/nodes) uses only these, so it is tested without DDS.
add_library(fjm_idl_types STATIC ${FJM_FASTDDS_DIR}/fjm.cxx ${FJM_FASTDDS_DIR}/fjm.h)
# (The include directories are read here: imported targets are visible only in this directory.)
get_target_property(FJM_FASTRTPS_INCLUDE_DIRS fastrtps INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(fjm_idl_types PUBLIC ${FJM_FASTDDS_DIR} ${FJM_FASTRTPS_INCLUDE_DIRS})
target_link_libraries(fjm_idl_types PUBLIC fastcdr)
set_target_properties(fjm_idl_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(fjm_idl_types fjm_idl_generate)

# fjm_idl_fastdds: the Fast DDS type supports (fjmPubSubTypes), for the transport.
add_library(fjm_idl_fastdds STATIC ${FJM_FASTDDS_DIR}/fjmPubSubTypes.cxx ${FJM_FASTDDS_DIR}/fjmPubSubTypes.h)
target_link_libraries(fjm_idl_fastdds PUBLIC fjm_idl_types fastrtps)
set_target_properties(fjm_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(fjm_idl_fastdds fjm_idl_generate)

find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  add_subdirectory(cyclone)
else()
  message(STATUS "Cyclone DDS not found: fjm_idl_cyclone is not built")
endif()
