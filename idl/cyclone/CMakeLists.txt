# Cyclone DDS C types of fjm.idl (idlc): the wire types of the Cyclone DDS backend
# (common/transport_cyclone) and of fjm-monitor. A directory of its own because idlc_generate
# writes into CMAKE_CURRENT_BINARY_DIR and its fjm.h must not shadow the Fast DDS one. Needs the
# C language (the top-level project enables it).
#
#   fjm_idl_cyclone_c  STATIC     the C types; consumers include "cyclone/fjm.h" (include dir
#                                 ${CMAKE_CURRENT_BINARY_DIR}/..), so a target can use both
#                                 vendors' fjm.h (the converters fjm::T <-> fjm_T do)
#   fjm_idl_cyclone    INTERFACE  the same with "fjm.h" on the include path (fjm-monitor)

idlc_generate(TARGET fjm_idl_cyclone_gen
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/../fjm.idl
  DEFAULT_EXTENSIBILITY final)

add_library(fjm_idl_cyclone_c STATIC)
# The generated target is an INTERFACE library carrying the .c/.h: linking it compiles them here.
target_link_libraries(fjm_idl_cyclone_c
  PRIVATE fjm_idl_cyclone_gen
  PUBLIC CycloneDDS::ddsc)
target_include_directories(fjm_idl_cyclone_c INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/..)
set_target_properties(fjm_idl_cyclone_c PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(fjm_idl_cyclone INTERFACE)
target_link_libraries(fjm_idl_cyclone INTERFACE fjm_idl_cyclone_c)
target_include_directories(fjm_idl_cyclone INTERFACE ${CMAKE_CURRENT_BINARY_DIR})
