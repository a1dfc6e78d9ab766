# handpose in a container. From the repository root:
#   docker build -f docker/Dockerfile -t handpose .
#   docker run --rm -p 8080:8080 handpose        (http://localhost:8080)
# Stage `build` compiles with docker/packages/build.txt; stage `runtime` carries only
# docker/packages/runtime.txt (the binary's shared libraries), the binary, web/ and the default
# database, built here at image build. Both install their list through docker/install-deps.sh, the
# script the README's commands and tests/run.sh use, so CI installs the same lists;
# tests/integration/docker checks runtime.txt against the built binary's ldd and this file's shape.

FROM debian:bookworm AS build
COPY docker/install-deps.sh /opt/handpose-deps/install-deps.sh
COPY docker/packages/build.txt /opt/handpose-deps/packages/build.txt
RUN bash /opt/handpose-deps/install-deps.sh build && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN cmake -S . -B /tmp/build -DCMAKE_BUILD_TYPE=Release -DHP_TESTS=OFF -DHP_BENCH=OFF \
    && cmake --build /tmp/build -j"$(nproc)" --target handpose \
    && install -D -m 0755 /tmp/build/server/handpose /out/usr/local/bin/handpose

FROM debian:bookworm AS runtime
COPY docker/install-deps.sh /opt/handpose-deps/install-deps.sh
COPY docker/packages/runtime.txt /opt/handpose-deps/packages/runtime.txt
RUN bash /opt/handpose-deps/install-deps.sh runtime \
    && rm -rf /var/lib/apt/lists/* /var/cache/apt/archives/*.deb /opt/handpose-deps \
    && useradd --system --uid 10001 --user-group --no-create-home --home-dir /nonexistent \
       --shell /usr/sbin/nologin handpose
COPY --from=build /out/ /
# The database is built once here, owned by root and read-only: the service only reads it.
# HP_BUILD_ARGS adds `handpose build` options (say "--views 4 --no-index" for a quick image).
# BuildKit reuses this layer while the binary's bytes are unchanged; web/ comes after it, so
# editing the page never rebuilds the database.
ARG HP_BUILD_ARGS=""
RUN mkdir -p /var/lib/handpose \
    && handpose build --out /var/lib/handpose/hand.db $HP_BUILD_ARGS \
    && chmod 0444 /var/lib/handpose/hand.db && chmod 0555 /var/lib/handpose
COPY web/ /usr/share/handpose/web/
USER handpose
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=15s --retries=3 \
    CMD ["/usr/local/bin/handpose", "healthcheck", "--url", "http://127.0.0.1:8080/healthz", "--timeout", "4"]
ENTRYPOINT ["/usr/local/bin/handpose"]
CMD ["serve", "--db", "/var/lib/handpose/hand.db", "--listen", "0.0.0.0:8080", "--web", "/usr/share/handpose/web"]
