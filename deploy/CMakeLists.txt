# Data files of the install tree: the Fast DDS XML profiles (common/app looks them up at
# <prefix>/share/fjm-ailc/qos/fjm_fastdds_profiles.xml) and the scenarios (the container image and
# deploy/compose.yaml refer to <prefix>/share/fjm-ailc/scenarios/*.yaml).
install(DIRECTORY qos/ DESTINATION share/fjm-ailc/qos FILES_MATCHING PATTERN "*.xml")
# The Cyclone DDS configurations (--dds cyclonedds looks up share/fjm-ailc/cyclonedds/
# cyclonedds_loopback.xml; the multicast and unicast-peer ones are for --profile).
install(FILES cyclonedds_loopback.xml cyclonedds_multicast.xml cyclonedds_peers.xml cyclonedds_shm.xml
        DESTINATION share/fjm-ailc/cyclonedds)
install(DIRECTORY scenarios/ DESTINATION share/fjm-ailc/scenarios FILES_MATCHING PATTERN "*.yaml")
# DDS-Security: the PKI script (the image's "pki" command, deploy/compose.yaml's one-shot step).
install(PROGRAMS security/make-pki.sh DESTINATION share/fjm-ailc/security)
