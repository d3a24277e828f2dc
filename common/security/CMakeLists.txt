# fjm_security: the DDS-Security files of one identity (deploy/security/make-pki.sh): where they
# are, and the start-up checks that turn an unusable file into one sentence and exit code 12
# (OpenSSL). No DDS: the Fast DDS services (fjm_app) and fjm-monitor (Cyclone) share it.
find_package(OpenSSL REQUIRED)
add_library(fjm_security STATIC src/security.cpp)
target_include_directories(fjm_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fjm_security PUBLIC fjm_cli PRIVATE OpenSSL::Crypto)
target_compile_features(fjm_security PUBLIC cxx_std_17)
