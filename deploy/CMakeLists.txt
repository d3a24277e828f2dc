# Data files of the install tree: the Fast DDS XML profiles (common/app looks them up at
# <prefix>/share/fjm-ailc/qos/fjm_fastdds_profiles.xml) and the scenarios (the container image and
# deploy/compose.yaml refer to <prefix>/share/fjm-ailc/scenarios/*.yaml).
install(DIRECTORY qos/ DESTINATION share/fjm-ailc/qos FILES_MATCHING PATTERN "*.xml")
install(DIRECTORY scenarios/ DESTINATION share/fjm-ailc/scenarios FILES_MATCHING PATTERN "*.yaml")
# DDS-Security: the PKI script (the image's "pki" command, deploy/compose.yaml's one-shot step).
install(PROGRAMS security/make-pki.sh DESTINATION share/fjm-ailc/security)
