# Every library of fjm-ailc, one CMake target each, lowest layer first. Each links only what it
# needs (see deploy/docs/architecture.md for the layers):
#
#   fjm_cli          exit-code table, command-line parsing, top-level catch-all (CLI11).
#   fjm_core         numerical core: plant, reference, error trajectory, fuzzy basis, laws,
#                    controller, figures. C++17 + Eigen only: no DDS, SQLite, logging or I/O.
#   fjm_scenario_io  YAML scenario files <-> fjm::Scenario (yaml-cpp), canonical dump and hash.
#   fjm_store        the learning history's SQLite file (SQLiteCpp). No DDS.
#   fjm_history      fjm-history's queries, CSV export and gnuplot figures (fjm_store). No DDS.
#   fjm_sweep        fjm-sweep's cases over any scenario key, the parallel in-process runner, its
#                    CSV, summary and figure (fjm_core, fjm_scenario_io). No DDS.
#   fjm_protocol     core structs <-> IDL wire types, learning chunks, sample checks (DDS types,
#                    no DDS entities).               [FJM_BUILD_SERVICES]
#   fjm_nodes        the service logic (plant, controller, memory nodes) fed by events through
#                    a port; its test double; the sample filter. No DDS entity. [FJM_BUILD_SERVICES]
#   fjm_transport_qos  the vendor-neutral QoS table of the topics (no DDS).  [FJM_BUILD_SERVICES]
#   fjm_transport    Fast DDS participant, typed readers and writers, topic QoS.  [FJM_BUILD_SERVICES]
#   fjm_transport_cyclone  the same on Cyclone DDS (C API), with the converters of the wire types.
#                                                    [FJM_BUILD_SERVICES, Cyclone DDS installed]
#   fjm_security     the DDS-Security files of an identity and their start-up checks (OpenSSL).
#                                                    [FJM_BUILD_SERVICES]
#   fjm_app          flags, logging, QoS profile lookup, signals of the service programs.
#                                                    [FJM_BUILD_SERVICES]
add_subdirectory(cli)
add_subdirectory(core)
add_subdirectory(scenario_io)
add_subdirectory(store)
add_subdirectory(history)
add_subdirectory(sweep)
if(FJM_BUILD_SERVICES)
  add_subdirectory(protocol)
  add_subdirectory(nodes)
  add_subdirectory(transport)
  if(TARGET fjm_idl_cyclone_c)
    add_subdirectory(transport_cyclone)
  endif()
  add_subdirectory(security)
  add_subdirectory(app)
endif()
