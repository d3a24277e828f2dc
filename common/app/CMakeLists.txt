# fjm_app: what every service process shares: common flags, logging, QoS profile lookup, signals,
# and the vendor-neutral DDS facade (fjm/app/backend.hpp) over fjm_transport (Fast DDS) and, when
# Cyclone DDS is installed, fjm_transport_cyclone (--dds cyclonedds).
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
file(GLOB FJM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fjm_app STATIC ${FJM_APP_SOURCES})
target_include_directories(fjm_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_app PUBLIC fjm_transport fjm_nodes fjm_cli fjm_security spdlog::spdlog CLI11::CLI11)
if(TARGET fjm_transport_cyclone)
  target_link_libraries(fjm_app PRIVATE fjm_transport_cyclone)
  target_compile_definitions(fjm_app PRIVATE FJM_HAVE_CYCLONEDDS)
endif()
target_compile_definitions(fjm_app PRIVATE
  FJM_SOURCE_QOS_PROFILE="${CMAKE_SOURCE_DIR}/deploy/qos/fjm_fastdds_profiles.xml"
  FJM_INSTALL_QOS_PROFILE="${CMAKE_INSTALL_PREFIX}/share/fjm-ailc/qos/fjm_fastdds_profiles.xml"
  FJM_SOURCE_CYCLONE_CONFIG="${CMAKE_SOURCE_DIR}/deploy/cyclonedds_loopback.xml"
  FJM_INSTALL_CYCLONE_CONFIG="${CMAKE_INSTALL_PREFIX}/share/fjm-ailc/cyclonedds/cyclonedds_loopback.xml")
