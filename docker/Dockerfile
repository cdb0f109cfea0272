# dpnav container image: dpnav-server (entrypoint), the dpnav CLI and
# dpnav-loadtest, with the example maps in /usr/share/dpnav/maps.
#
# Build from the repository root (the build context must be the repo):
#   docker build -f docker/Dockerfile -t dpnav:latest .
# Run (flags come from DPNAV_* environment variables, or append --flags):
#   docker run --rm -p 50051:50051 -p 9090:9090 -v dpnav-maps:/var/lib/dpnav/maps dpnav:latest
#
# Checked without a Docker engine by scripts/check-deploy.sh (every apt
# package below exists, every COPY source is in the repo).

# ---------------------------------------------------------------------------
# Build stage: the build subset of the Debian 12 packages CI installs
# (scripts/install-deps.sh --build: toolchain and libraries; it is the one
# list), then a Release build without tests or benchmarks.
FROM debian:bookworm AS build

COPY scripts/install-deps.sh /tmp/install-deps.sh
RUN bash /tmp/install-deps.sh --build && rm -rf /var/lib/apt/lists/*

# Only the sources the build needs (tests/ and bench/ are switched off), so
# local build directories in the work tree never reach the image.
WORKDIR /src
COPY CMakeLists.txt ./
COPY proto/ proto/
COPY core/ core/
COPY server/ server/
COPY client/ client/

# The compiler cache lives in a BuildKit cache mount: it outlives the layer,
# so a rebuild after a source change compiles only the changed files.
ENV CCACHE_DIR=/root/.cache/ccache CCACHE_BASEDIR=/src CCACHE_MAXSIZE=4G
RUN --mount=type=cache,target=/root/.cache/ccache \
    cmake -S /src -B /build -G Ninja \
      -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_C_COMPILER_LAUNCHER=ccache \
      -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DCMAKE_INSTALL_PREFIX=/usr/local \
      -DDPNAV_BUILD_TESTS=OFF \
      -DDPNAV_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j"$(nproc)" \
 && DESTDIR=/stage cmake --install /build --strip \
 && for b in dpnav-server dpnav dpnav-loadtest; do \
      test -x "/stage/usr/local/bin/$b" || { \
        echo "cmake --install did not install bin/$b: add install(TARGETS $b) to its CMakeLists.txt" >&2; \
        exit 1; }; \
    done

# ---------------------------------------------------------------------------
# Runtime stage: only the shared libraries the binaries load (apt pulls their
# own dependencies such as libre2-9 and libc-ares2), plus rsvg-convert, which
# RenderPath runs for PNG pictures (without it PNG answers FAILED_PRECONDITION).
FROM debian:bookworm-slim AS runtime

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      libgrpc++1.51 \
      libgrpc29 \
      libprotobuf32 \
      libabsl20220623 \
      libspdlog1.10 \
      libfmt9 \
      libyaml-cpp0.7 \
      libcivetweb1 \
      libssl3 \
      librsvg2-bin \
 && rm -rf /var/lib/apt/lists/*

# A fixed numeric non-root user, so Kubernetes' runAsNonRoot can verify it and
# a volume's fsGroup can match it.
RUN groupadd --system --gid 10001 dpnav \
 && useradd --system --uid 10001 --gid 10001 --home-dir /var/lib/dpnav \
      --no-create-home --shell /usr/sbin/nologin dpnav \
 && install -d -o 10001 -g 10001 -m 0750 /var/lib/dpnav /var/lib/dpnav/maps

# Only the programs: the install also holds the client library, headers and
# CMake package for developers, which a server image does not need.
COPY --from=build /stage/usr/local/bin/ /usr/local/bin/
COPY examples/maps/ /usr/share/dpnav/maps/

# Fail the image build, not the first container start, when a library is missing.
RUN ldconfig \
 && for b in /usr/local/bin/dpnav-server /usr/local/bin/dpnav /usr/local/bin/dpnav-loadtest; do \
      if ldd "$b" | grep 'not found'; then \
        echo "$b: a shared library is missing from the runtime stage's apt list" >&2; \
        exit 1; \
      fi; \
    done

# dpnav-server reads every flag from DPNAV_<FLAG> as well (`dpnav-server --help`
# lists the flags; the command line wins over the environment).
# DPNAV_WORKERS defaults to the machine's cores, which a container limit does
# not change: set it to the CPU limit (docker-compose.yml and k8s/ do).
ENV DPNAV_LISTEN=0.0.0.0 \
    DPNAV_PORT=50051 \
    DPNAV_METRICS_PORT=9090 \
    DPNAV_MAP_STORE=/var/lib/dpnav/maps

USER 10001:10001
WORKDIR /var/lib/dpnav
VOLUME ["/var/lib/dpnav/maps"]
EXPOSE 50051 9090

# grpc.health.v1 through the CLI; NOT_SERVING (exit != 0) until the store is
# read and again while draining on SIGTERM. The call's own deadline stays
# below --timeout so a stuck server fails the check cleanly.
HEALTHCHECK --interval=10s --timeout=5s --start-period=30s --retries=3 \
  CMD dpnav --server "127.0.0.1:${DPNAV_PORT}" --deadline-ms 3000 health || exit 1

# Exec form: the server is PID 1 and gets SIGTERM itself (graceful drain).
STOPSIGNAL SIGTERM
ENTRYPOINT ["dpnav-server"]
