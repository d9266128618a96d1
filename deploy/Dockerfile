# A rayfarm-worker image: Debian 12, built with the project's own dependency script.
#   docker build -f deploy/Dockerfile -t rayfarm .          (from the repository root)
#   docker run --rm --user "$(id -u)" -v "$PWD/keys:/keys:ro" rayfarm \
#       --connect tcp://render-host:5555 --threads 8 \
#       --key /keys/worker1.key --coordinator-key /keys/coordinator.pub
# Build from a git checkout (.git in the context): CMake stamps the git revision into the
# binaries as the build id that coordinator and workers compare. The same image also holds
# the rayfarm command for a coordinator (see deploy/k8s/).

FROM debian:12 AS build
WORKDIR /src
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN apt-get update -q && apt-get install -y -q --no-install-recommends git ca-certificates \
    && bash deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
    && cmake --build /build --target rayfarm-worker rayfarm -j "$(nproc)"

FROM debian:12-slim
# Runtime libraries only; apt pulls in their own dependencies. libopenimageio2.4 serves the
# image module (textures, output files), which the binaries load only when they need it;
# libpng16-16 writes PNG without it; cpp-httplib, SQLite and libsodium serve `rayfarm serve`
# and the verbs that talk to it.
RUN apt-get update -q && apt-get install -y -q --no-install-recommends \
        libzmq5 libprotobuf32 libopenimageio2.4 libpng16-16 libspdlog1.10 libfmt9 \
        libtinyobjloader2rc10 libcpp-httplib0.11 libsqlite3-0 libsodium23 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin rayfarm
COPY --from=build /build/bin/rayfarm-worker /build/bin/rayfarm /usr/local/bin/
# The OpenImageIO module, loaded on the first image read or write from ../lib of the binaries.
COPY --from=build /build/lib/librayfarm_image_oiio.so /usr/local/lib/
USER 10001
# SIGTERM (docker stop) makes the worker give its tiles back and exit 0.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/rayfarm-worker"]
CMD ["--help"]
