# fjm_transport_qos: the vendor-neutral QoS table of the topics and the neutral statuses
# (fjm/transport/qos_table.hpp). No DDS: shared by the Fast DDS and the Cyclone DDS glue.
add_library(fjm_transport_qos STATIC src/qos_table.cpp src/handshake_watch.cpp)
target_include_directories(fjm_transport_qos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(fjm_transport_qos PUBLIC cxx_std_17)
set_target_properties(fjm_transport_qos PROPERTIES POSITION_INDEPENDENT_CODE ON)

# fjm_transport: the DDS glue of the services (Fast DDS). RAII participant, typed writers and
# readers with the QoS of the topics table, XML profile loading.
find_package(fastrtps REQUIRED)
find_package(spdlog REQUIRED)

add_library(fjm_transport STATIC
  src/participant.cpp
  src/qos.cpp
  src/reader.cpp
  src/writer.cpp)
target_include_directories(fjm_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_transport
  PUBLIC fjm_transport_qos fjm_idl_fastdds fastrtps
  PRIVATE spdlog::spdlog)
target_compile_features(fjm_transport PUBLIC cxx_std_17)
