# fjm_transport_cyclone: the Cyclone DDS glue of the services (C API, ddsc), the second backend
# beside fjm_transport (Fast DDS): RAII participant (with an explicit configuration, or Cyclone's
# $CYCLONEDDS_URI lookup), typed writers and readers of the C++ wire types with the one QoS
# table (fjm_transport_qos), and the converters fastddsgen's C++ types <-> idlc's C types.
# Configured only when Cyclone DDS is installed (idl/cyclone defines fjm_idl_cyclone_c).
find_package(CycloneDDS REQUIRED)
find_package(spdlog REQUIRED)
add_library(fjm_transport_cyclone STATIC
  src/convert.cpp
  src/endpoints.cpp
  src/participant.cpp
  src/qos.cpp)
target_include_directories(fjm_transport_cyclone PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_transport_cyclone
  PUBLIC fjm_transport_qos fjm_idl_types fjm_idl_cyclone_c CycloneDDS::ddsc
  PRIVATE spdlog::spdlog)
target_compile_features(fjm_transport_cyclone PUBLIC cxx_std_17)
