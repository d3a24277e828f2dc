# Wire types generated from fjm.idl at build time (no generated file is committed).
#
#   fjm_idl_fastdds  STATIC  Fast DDS C++ types (fastddsgen), headers in ${CMAKE_CURRENT_BINARY_DIR}/fastdds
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

add_library(fjm_idl_fastdds STATIC ${FJM_FASTDDS_GENERATED})
target_include_directories(fjm_idl_fastdds PUBLIC ${FJM_FASTDDS_DIR})
target_link_libraries(fjm_idl_fastdds PUBLIC fastrtps fastcdr)
set_target_properties(fjm_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)

find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  add_subdirectory(cyclone)
else()
  message(STATUS "Cyclone DDS not found: fjm_idl_cyclone is not built")
endif()
