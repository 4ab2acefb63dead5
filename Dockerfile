# slidecheck service image: build in the Rust image, run on a small Debian
# with a non-root user; the database lives in the /data volume.
# (No Docker engine in CI: this file is kept simple and checked by reading.)

FROM rust:1-slim-bookworm AS build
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

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /app --shell /usr/sbin/nologin slidecheck \
    && mkdir -p /app /data && chown slidecheck /data
WORKDIR /app
COPY --from=build /src/target/release/slidecheck /usr/local/bin/slidecheck
COPY --from=build /src/static /app/static
USER slidecheck
VOLUME /data
EXPOSE 8080
ENTRYPOINT ["slidecheck"]
CMD ["serve", "--addr", "0.0.0.0:8080", "--data", "/data", "--static-dir", "/app/static"]
