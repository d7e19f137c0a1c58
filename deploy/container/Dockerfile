# clasp daemon image (Debian 12, the project's packages). NOT BUILT OR RUN HERE: docker cannot run
# in the project sandbox, so this recipe is untested.
#   docker build -f deploy/container/Dockerfile -t clasp .
#   docker run --rm --ipc=host --network=host -e CLASP_DDS_DOMAIN=7 clasp
# --ipc=host lets clients on the host use the shared-memory transport; --network=host keeps
# discovery on the host's 127.0.0.1 (the loopback profile never leaves loopback).
# One stage with the build dependencies: larger, but it needs no guessed runtime package names.
FROM debian:12
COPY deploy/install-deps.sh /src/deploy/install-deps.sh
RUN bash /src/deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DCLASP_NATIVE=OFF -DCLASP_BUILD_TESTS=OFF \
      -DCLASP_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j"$(nproc)" --target clasp-server clasp \
 && cp /build/server/clasp-server /build/client/clasp /usr/local/bin/
WORKDIR /src
VOLUME /var/lib/clasp
CMD ["clasp-server", "--config", "/src/deploy/clasp.json", "--index-dir", "/var/lib/clasp/index"]
