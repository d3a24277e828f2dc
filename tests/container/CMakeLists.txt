# The container test (tests/container/run_container_test.sh): podman image of docker/Dockerfile,
# memory + plant + controller as containers on one podman network, history and JSON checks.
# Needs root, podman, runc and debootstrap; skipped (exit 77) without them. Cold (debootstrap,
# apt in the build stage, full compile) it takes far longer than the unit tests: it carries the
# label "container", exclude it from the default run with `ctest -LE container`, run it alone
# with `ctest -L container` (or `bash tests/container/run_container_test.sh`).
add_test(NAME container.distributed_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_container_test.sh)
set_tests_properties(container.distributed_run PROPERTIES
  LABELS "container;slow"
  SKIP_RETURN_CODE 77
  RUN_SERIAL TRUE
  TIMEOUT 3600)

# The compose file is valid for Docker Compose (docker-compose v1 validates without an engine).
add_test(NAME container.compose_config
  COMMAND bash -c "command -v docker-compose >/dev/null || exit 77; docker-compose -f ${CMAKE_SOURCE_DIR}/deploy/compose.yaml config -q")
set_tests_properties(container.compose_config PROPERTIES LABELS "container;slow" SKIP_RETURN_CODE 77)
