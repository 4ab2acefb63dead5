# slidecheck service image: build in the Rust image, run on a small Debian
# with a non-root user; the database lives in the /data volume.
# (No Docker engine in CI: this file is kept simple and checked by reading.)

# Base images pinned to releases, not moving tags: the Rust the tests run
# with (1.95) on Debian 12, and Debian's 12.12 point release. Bump them on
# purpose. (Written without a Docker engine or the network to pull them: the
# tags follow the images' published naming, not a pull.)
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# Cache the dependencies: build once with the manifest only.
# (The benches are copied because the manifest names them.)
COPY Cargo.toml Cargo.lock ./
COPY benches benches
RUN mkdir -p src && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && cargo build --release --locked && rm -rf src
COPY . .
# Make sure the real sources are newer than the cached placeholder build.
RUN touch src/main.rs src/lib.rs && cargo build --release --locked --bin slidecheck

FROM debian:12.12-slim
RUN useradd --system --uid 10001 --home-dir /app --shell /usr/sbin/nologin slidecheck \
    && mkdir -p /app /data && chown 10001 /data
WORKDIR /app
COPY --from=build /src/target/release/slidecheck /usr/local/bin/slidecheck
COPY --from=build /src/static /app/static
# Numeric, so that a runtime that cannot read /etc/passwd (or a policy that
# asks for a non-root uid) knows it is not root.
USER 10001
VOLUME /data
EXPOSE 8080
ENV SLIDECHECK_ADDR=0.0.0.0:8080
# The slim image has no curl: the binary asks its own /livez. Liveness,
# not readiness or /healthz: what an unhealthy container gets is a
# restart, which mends no full disk or lost database.
HEALTHCHECK --interval=30s --timeout=6s --start-period=10s --retries=3 \
    CMD ["slidecheck", "healthcheck", "--probe", "live", "--timeout", "5"]
ENTRYPOINT ["slidecheck"]
CMD ["serve", "--data", "/data", "--static-dir", "/app/static"]
