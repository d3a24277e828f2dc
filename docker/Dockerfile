# One image for every fjm-ailc service (plant, controller, memory, monitor, sim, sweep, history).
#
#   docker build -f docker/Dockerfile -t fjm-ailc .          # from the repository root
#   docker run --rm fjm-ailc --help                           # lists the services
#   docker run --rm fjm-ailc sim --json /opt/fjm-ailc/share/fjm-ailc/scenarios/short_m1_T1.yaml
#
# With podman and no registry (this project's test machines) see docker/README.md: the two base
# images below are a debootstrap'd Debian 12 imported under these names, and the build runs with
# --pull=never --network host.
#
# Build args: FJM_JOBS (parallel compile jobs, default 2), FJM_UID (uid of the user fjm, 10001).

ARG FJM_PREFIX=/opt/fjm-ailc

# ---------------------------------------------------------------------------------------------
# build stage: the -dev packages of deploy/install-deps.sh, CMake Release, installed to the prefix
FROM debian:bookworm AS build
ARG FJM_PREFIX
ARG FJM_JOBS=2
ENV DEBIAN_FRONTEND=noninteractive
# Only the package list first, so that a source change does not re-run apt. ccache: with the
# cache mount below a source change recompiles only what changed (BuildKit / buildah).
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN bash /tmp/install-deps.sh ccache && apt-get clean && rm -rf /var/lib/apt/lists/*
ENV CCACHE_DIR=/ccache
WORKDIR /src
COPY . .
RUN --mount=type=cache,target=/ccache,id=fjm-ailc-ccache \
    cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release \
        -DFJM_BUILD_TESTS=OFF -DFJM_BUILD_BENCH=OFF \
        -DCMAKE_INSTALL_PREFIX=${FJM_PREFIX} \
        -DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
 && cmake --build /build -j${FJM_JOBS} \
 && cmake --install /build --strip \
 && (ccache --show-stats | grep -Ei 'hits|misses' || true) \
 && test -x ${FJM_PREFIX}/bin/fjm-plant && test -x ${FJM_PREFIX}/bin/fjm-controller \
 && test -f ${FJM_PREFIX}/share/fjm-ailc/qos/fjm_fastdds_profiles.xml

# ---------------------------------------------------------------------------------------------
# runtime stage: shared libraries only (Debian 12 runtime package names), binaries, scenarios,
# QoS profiles; non-root user fjm; /data is the volume for the SQLite history.
FROM debian:bookworm-slim AS runtime
ARG FJM_PREFIX
ARG FJM_UID=10001
ENV DEBIAN_FRONTEND=noninteractive
# libfastrtps2.9 + libfastcdr1: Fast DDS; libddsc0debian: Cyclone DDS (fjm-monitor, and the
# services with --dds cyclonedds: both vendors are linked into every service);
# libsqlitecpp is a static library in Debian (no runtime package), libsqlite3-0 is what it needs;
# CLI11, Eigen, nlohmann-json are header-only. sqlite3 (the CLI, 1.5 MB) to inspect the history.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
        libfastrtps2.9 libfastcdr1 \
        libddsc0debian \
        libyaml-cpp0.7 libspdlog1.10 libfmt9 \
        libsqlite3-0 sqlite3 \
        openssl \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin \
 && groupadd --system --gid ${FJM_UID} fjm \
 && useradd --system --uid ${FJM_UID} --gid fjm --home-dir /data --no-create-home \
        --shell /usr/sbin/nologin fjm \
 && mkdir -p /data /pki/ca /pki/plant /pki/controller /pki/memory /pki/viewer \
 && chown fjm:fjm /data && chown -R fjm:fjm /pki
COPY --from=build ${FJM_PREFIX} ${FJM_PREFIX}
COPY docker/entrypoint.sh /usr/local/bin/fjm-entrypoint
# Fail the build, not the first run, when a runtime library is missing.
RUN chmod 0755 /usr/local/bin/fjm-entrypoint \
 && ! ldd ${FJM_PREFIX}/bin/fjm-* | grep 'not found'
ENV PATH=${FJM_PREFIX}/bin:${PATH} \
    FJM_PREFIX=${FJM_PREFIX} \
    FJM_QOS_PROFILE=${FJM_PREFIX}/share/fjm-ailc/qos/fjm_fastdds_profiles.xml
USER fjm
WORKDIR /data
VOLUME ["/data"]
ENTRYPOINT ["/usr/local/bin/fjm-entrypoint"]
CMD ["--help"]
