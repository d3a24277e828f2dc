# fjm-ailc on one host with Docker Compose (or podman-compose): learning memory, plant and
# controller as three containers of one image (docker/Dockerfile) on one network, one DDS domain,
# DDS over UDP (shared memory does not cross containers: participant profile "udp_only").
#
#   docker compose -f deploy/compose.yaml up --build            # build the image, run the demo
#   docker compose -f deploy/compose.yaml logs -f controller    # per-iteration JSON lines
#   docker compose -f deploy/compose.yaml --profile monitor up  # also the Cyclone DDS monitor
#   docker compose -f deploy/compose.yaml --profile realtime up memory plant-rt controller-rt
#                                                               # the real-time pair (SCHED_FIFO)
#   docker compose -f deploy/compose.yaml down                  # keeps the history volume
#
# Environment (defaults in brackets):
#   FJM_IMAGE     image name                                   [fjm-ailc:latest]
#   FJM_DOMAIN    DDS domain id                                [0]
#   FJM_SCENARIO  scenario file inside the image               [paper_m1_kc0.07.yaml]
#   FJM_RUN_ID    run id (a restarted controller resumes it)   [paper-m1]
# The SQLite history is /data/fjm-memory.db in the named volume "fjm-history":
#   docker compose -f deploy/compose.yaml run --rm --no-deps memory sqlite3 /data/fjm-memory.db \
#     'SELECT run_id, iteration, J FROM iterations'
#
# Validate without an engine: docker-compose -f deploy/compose.yaml config
#
# DDS-Security is on (deploy/docs/security.md): the one-shot service "pki" runs
# deploy/security/make-pki.sh into the volumes below when they hold no PKI yet (a later "up"
# keeps the keys; rotate with: docker compose -f deploy/compose.yaml run --rm pki pki /pki --rotate).
# Each service mounts only its own identity, read-only, at /security: fjm-id-plant,
# fjm-id-controller, fjm-id-memory, fjm-id-viewer (the monitor). The CA keys stay in fjm-pki-ca,
# mounted only into "pki". FJM_SECURITY=none runs unauthenticated (not recommended).

x-fjm-service: &fjm-service
  image: ${FJM_IMAGE:-fjm-ailc:latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
  environment:
    FJM_DOMAIN: "${FJM_DOMAIN:-0}"
    FJM_SECURITY: "${FJM_SECURITY:-/security}"
  depends_on:
    pki:
      condition: service_completed_successfully
  networks:
    - fjm
  stop_grace_period: 15s

services:
  # One-shot: makes the PKI (identity and permissions CAs, one identity per role) when there is
  # none; exits 0 and stays stopped.
  pki:
    image: ${FJM_IMAGE:-fjm-ailc:latest}
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: [pki, /pki]
    volumes:
      - fjm-pki-ca:/pki/ca
      - fjm-id-plant:/pki/plant
      - fjm-id-controller:/pki/controller
      - fjm-id-memory:/pki/memory
      - fjm-id-viewer:/pki/viewer
    restart: "no"

  memory:
    <<: *fjm-service
    command:
      - memory
      - --db
      - /data/fjm-memory.db
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --profile-name
      - udp_only
    volumes:
      - fjm-history:/data
      - fjm-id-memory:/security:ro
    restart: unless-stopped

  plant:
    <<: *fjm-service
    command:
      - plant
      - --scenario
      - "${FJM_SCENARIO:-/opt/fjm-ailc/share/fjm-ailc/scenarios/paper_m1_kc0.07.yaml}"
      - --run-id
      - "${FJM_RUN_ID:-paper-m1}"
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --profile-name
      - udp_only
    volumes:
      - fjm-id-plant:/security:ro
    restart: unless-stopped

  # Exits 0 when the run is complete (then it stays stopped); after a crash it is restarted and
  # resumes at the first iteration the memory has not committed.
  controller:
    <<: *fjm-service
    command:
      - controller
      - --scenario
      - "${FJM_SCENARIO:-/opt/fjm-ailc/share/fjm-ailc/scenarios/paper_m1_kc0.07.yaml}"
      - --run-id
      - "${FJM_RUN_ID:-paper-m1}"
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --profile-name
      - udp_only
      - --json
    volumes:
      - fjm-id-controller:/security:ro
    depends_on:
      pki:
        condition: service_completed_successfully
      memory:
        condition: service_started
      plant:
        condition: service_started
    restart: on-failure

  # Optional: another vendor's DDS (Cyclone, default UDP configuration) prints the tracking
  # error and the iteration summaries. Started only with --profile monitor.
  monitor:
    <<: *fjm-service
    command:
      - monitor
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --run-id
      - "${FJM_RUN_ID:-paper-m1}"
    volumes:
      - fjm-id-viewer:/security:ro
    profiles:
      - monitor

  # Opt-in real-time pair (deploy/docs/realtime.md): fjm-plant --realtime at the
  # scenario's dt and its controller, SCHED_FIFO with locked memory, each on its own CPU. Needs
  # CAP_SYS_NICE (SCHED_FIFO), an rtprio limit >= the priority, CAP_IPC_LOCK or an unlimited
  # memlock limit (mlockall), and the CPUs in the cpuset. Without them the services warn and run
  # with normal scheduling. Its own run id, so it never meets the lockstep pair above:
  #   docker compose -f deploy/compose.yaml --profile realtime up memory plant-rt controller-rt
  # Environment: FJM_RT_PRIORITY [50], FJM_RT_PLANT_CPU [0], FJM_RT_CONTROLLER_CPU [1],
  #   FJM_RT_RUN_ID [paper-m1-rt].
  plant-rt:
    <<: *fjm-service
    command:
      - plant
      - --scenario
      - "${FJM_SCENARIO:-/opt/fjm-ailc/share/fjm-ailc/scenarios/paper_m1_kc0.07.yaml}"
      - --run-id
      - "${FJM_RT_RUN_ID:-paper-m1-rt}"
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --profile-name
      - udp_only
      - --realtime
      - --rt-priority
      - "${FJM_RT_PRIORITY:-50}"
    cap_add: [SYS_NICE, IPC_LOCK]
    ulimits:
      rtprio: 99
      memlock: -1
    cpuset: "${FJM_RT_PLANT_CPU:-0}"
    volumes:
      - fjm-id-plant:/security:ro
    restart: unless-stopped
    profiles:
      - realtime

  controller-rt:
    <<: *fjm-service
    command:
      - controller
      - --scenario
      - "${FJM_SCENARIO:-/opt/fjm-ailc/share/fjm-ailc/scenarios/paper_m1_kc0.07.yaml}"
      - --run-id
      - "${FJM_RT_RUN_ID:-paper-m1-rt}"
      - --domain
      - "${FJM_DOMAIN:-0}"
      - --profile-name
      - udp_only
      - --json
      - --rt-priority
      - "${FJM_RT_PRIORITY:-50}"
    cap_add: [SYS_NICE, IPC_LOCK]
    ulimits:
      rtprio: 99
      memlock: -1
    cpuset: "${FJM_RT_CONTROLLER_CPU:-1}"
    volumes:
      - fjm-id-controller:/security:ro
    depends_on:
      pki:
        condition: service_completed_successfully
      memory:
        condition: service_started
      plant-rt:
        condition: service_started
    restart: on-failure
    profiles:
      - realtime

networks:
  fjm:
    driver: bridge

volumes:
  fjm-history: {}
  fjm-pki-ca: {}
  fjm-id-plant: {}
  fjm-id-controller: {}
  fjm-id-memory: {}
  fjm-id-viewer: {}
