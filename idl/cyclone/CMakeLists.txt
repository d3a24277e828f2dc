# Cyclone DDS C types of fjm.idl (idlc), for a monitor of another vendor on the same domain.
# A directory of its own because idlc_generate writes into CMAKE_CURRENT_BINARY_DIR and its
# fjm.h must not shadow the Fast DDS one. Needs the C language (the top-level project enables it).

idlc_generate(TARGET fjm_idl_cyclone_gen
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/../fjm.idl
  DEFAULT_EXTENSIBILITY final)

add_library(fjm_idl_cyclone STATIC)
# The generated target is an INTERFACE library carrying the .c/.h: linking it compiles them here.
target_link_libraries(fjm_idl_cyclone
  PRIVATE fjm_idl_cyclone_gen
  PUBLIC CycloneDDS::ddsc)
target_include_directories(fjm_idl_cyclone PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
