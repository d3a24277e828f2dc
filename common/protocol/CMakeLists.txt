# fjm_protocol: conversions between the core's structs and the IDL wire types, learning chunks,
# and sample checks shared by the services (no DDS entities, no I/O).
add_library(fjm_protocol STATIC src/protocol.cpp)
target_include_directories(fjm_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_protocol PUBLIC fjm_core fjm_idl_types)
