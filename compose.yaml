# Two slidecheck instances on one PostgreSQL (docs/scaling.md):
#
#   docker compose up --build
#
# then http://localhost:8081 and http://localhost:8082 serve the same jobs;
# put a load balancer in front of both for one address. Stop either
# (`docker compose kill slidecheck-a`): its running jobs finish on the other
# within the lease (10 s). Not run in CI (no Docker engine there); the test
# `instances::compose_yaml_starts_postgres_and_two_instances_on_it` parses it.
#
# The password here is a placeholder for a local trial: set your own
# (POSTGRES_PASSWORD and the URL's) before exposing anything.

x-slidecheck: &slidecheck
  build: .
  image: slidecheck
  command: ["serve", "--static-dir", "/app/static", "--allowed-hosts", "*"]
  environment:
    DATABASE_URL: postgres://slidecheck:slidecheck@postgres:5432/slidecheck
    SLIDECHECK_ADDR: 0.0.0.0:8080
    # On `docker compose stop`, /readyz fails for 5 s before the instance
    # stops taking requests: a load balancer probing every 2 s drops it.
    SLIDECHECK_DRAIN: "5"
  # Readiness here: this is what a load balancer in front of both (or a
  # service depending on them) should wait for.
  healthcheck:
    test: ["CMD", "slidecheck", "healthcheck", "--probe", "ready", "--timeout", "2"]
    interval: 2s
    timeout: 3s
    retries: 3
  # The drain (5 s) and the running jobs' grace (20 s) before Docker kills.
  stop_grace_period: 30s
  depends_on:
    postgres:
      condition: service_healthy
  restart: unless-stopped

services:
  postgres:
    # PostgreSQL 15, as the tests run against (Debian 12's).
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: slidecheck
      POSTGRES_PASSWORD: slidecheck
      POSTGRES_DB: slidecheck
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "slidecheck", "-d", "slidecheck"]
      interval: 2s
      timeout: 5s
      retries: 30

  slidecheck-a:
    <<: *slidecheck
    ports:
      - "8081:8080"

  slidecheck-b:
    <<: *slidecheck
    ports:
      - "8082:8080"

volumes:
  postgres-data:
