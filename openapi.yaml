openapi: 3.1.0
info:
  title: slidecheck
  version: 0.1.0
  summary: Design checks for water slides by simulating the ride.
  description: |
    Post a water-slide design, get back the ride: the summary, the EN 1069-1
    verdict, the danger zones along the chute and the time series.

    Simulations are jobs: `POST /api/v1/simulations` validates the request at
    once (the same validation and messages as the command line) and answers
    `202` with the job and a `Location`; a worker pool sized to the cores runs
    it. `?wait=S` holds the answer until the job has ended (at most the
    service's cap, 60 s by default), so a script can post and read in one call.

    Every error is `application/problem+json` (RFC 9457). Invalid input of any
    kind is a 4xx: malformed JSON `400`, wrong content type `415`, a body over
    the limit (8 MiB by default) `413`, an invalid design or options `422` with
    `errors` giving each failing field's path, an unknown id `404`, a method a
    route does not accept `405`, a full queue `429` with `Retry-After`.

    Limits (defaults; each is a setting of `slidecheck serve`, and each
    error names the one it hit): bodies up to 8 MiB (`413`,
    `max_body_bytes`), sent within 30 s of their headers (`408`,
    `body_read_timeout_s`), headers within 10 s (the connection is
    closed), at most 4 bodies read and parsed at once (then a wait, `503`
    after the body timeout), 8,192 open connections, 64 from one address
    (then its quietest is closed to make room); a design of at most
    100 000 elements or points and 10 000 sections, an axis of at most
    5 000 m; per ride at most 600 s of simulated time, 2 000 000 steps and
    100 000 series samples (`422` at the option); a check of at most
    10 000 rides (`max_check_rides`); wall time 120 s per simulation and
    300 s per check (the job fails with `wall-time-exceeded`); 256 jobs
    waiting (`429`, `queue_capacity`), one running per worker (one worker
    per core).

    Access (docs/security.md): open by default (on loopback). With
    `SLIDECHECK_API_TOKEN` set, the write operations (submitting and
    cancelling jobs) need `Authorization: Bearer <token>` and reads stay
    open. Once an API key exists (`slidecheck keys create`) or with
    `--require-keys`, every `/api/v1` operation but defaults and examples
    needs `Authorization: Bearer sck_...` (`401` without a live key); a
    client key lists, reads and cancels only its own jobs (another's is a
    `404`), an admin key all. A `Host` not on the allowlist (by default on
    loopback: localhost, 127.0.0.1, [::1]) is a `421`. Every answer carries
    `X-Content-Type-Options: nosniff` and a `Content-Security-Policy`.
  license:
    name: Proprietary
servers:
  - url: http://127.0.0.1:8080
tags:
  - name: simulations
  - name: checks
  - name: comparisons
  - name: diffs
  - name: geometry
  - name: defaults
  - name: examples
  - name: operations
paths:
  /api/v1/simulations:
    post:
      tags: [simulations]
      operationId: submitSimulation
      summary: Submit a simulation job.
      description: |
        Answers `202` with the job (status `queued`) and its `Location`. An
        identical earlier submission (same design and options, by content hash)
        that is queued, running or done is returned instead of a new job, with
        `reused: true`. With `?wait=S` the answer is `200` once the job has
        ended within the wait, else `202` as without it.
      security: [{}, {bearerAuth: []}]
      parameters:
        - $ref: '#/components/parameters/Wait'
        - $ref: '#/components/parameters/CsvName'
        - $ref: '#/components/parameters/CsvTubeRadius'
        - $ref: '#/components/parameters/CsvOpenAngle'
        - $ref: '#/components/parameters/CsvFriction'
        - $ref: '#/components/parameters/CsvWaterFlow'
        - $ref: '#/components/parameters/CsvSmoothing'
        - $ref: '#/components/parameters/CsvUnits'
        - $ref: '#/components/parameters/CsvUpAxis'
        - $ref: '#/components/parameters/CsvModel'
        - $ref: '#/components/parameters/CsvRuleSet'
        - $ref: '#/components/parameters/CsvRider'
      requestBody:
        required: true
        content:
          text/csv:
            schema:
              type: string
              description: 'A CAD centreline, `x,y,z` per line, as for `POST /api/v1/geometry`; the design fields and options in the query. The job''s design (`/design`) is the design read.'
          application/json:
            schema: {$ref: '#/components/schemas/SimulationRequest'}
            examples:
              short:
                summary: A short tube, a child rider.
                value: {design: {name: Short tube, start: {position_m: [0, 0, 6], heading_deg: 0, slope_deg: -12}, elements: [{type: straight, length_m: 10}, {type: bend, bend_radius_m: 5, angle_deg: 60, turn_deg: 0}, {type: straight, length_m: 8}]}, options: {rider: child}}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The job ended within `?wait=S`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
          links:
            GetSimulation:
              operationId: getSimulation
              parameters: {id: '$response.body#/id'}
            GetSeries:
              operationId: getSimulationSeries
              parameters: {id: '$response.body#/id'}
            GetDesign:
              operationId: getSimulationDesign
              parameters: {id: '$response.body#/id'}
            CancelSimulation:
              operationId: cancelSimulation
              parameters: {id: '$response.body#/id'}
        '202':
          description: Accepted; poll the `Location`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
          links:
            GetSimulation:
              operationId: getSimulation
              parameters: {id: '$response.body#/id'}
            GetSeries:
              operationId: getSimulationSeries
              parameters: {id: '$response.body#/id'}
            GetDesign:
              operationId: getSimulationDesign
              parameters: {id: '$response.body#/id'}
            CancelSimulation:
              operationId: cancelSimulation
              parameters: {id: '$response.body#/id'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/InvalidInput'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/Unavailable'}
        default: {$ref: '#/components/responses/Internal'}
    get:
      tags: [simulations]
      operationId: listSimulations
      summary: Simulation jobs, newest first, filtered by design name, design hash, time and status, in pages by cursor.
      parameters:
        - $ref: '#/components/parameters/ListLimit'
        - $ref: '#/components/parameters/ListStatus'
        - $ref: '#/components/parameters/ListDesignName'
        - $ref: '#/components/parameters/ListDesignSha256'
        - $ref: '#/components/parameters/ListSince'
        - $ref: '#/components/parameters/ListUntil'
        - $ref: '#/components/parameters/ListCursor'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The jobs, without their results.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobList'}
        '400': {$ref: '#/components/responses/BadRequest'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/simulations/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [simulations]
      operationId: getSimulation
      summary: A job's status, progress and, once done, its result.
      parameters:
        - $ref: '#/components/parameters/Wait'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The job.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
    delete:
      tags: [simulations]
      operationId: cancelSimulation
      summary: Cancel a queued or running job.
      security: [{}, {bearerAuth: []}]
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The job, now `cancelled` (also when it already was).
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/simulations/{id}/series:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [simulations]
      operationId: getSimulationSeries
      summary: The time series of a done job, as JSON or CSV.
      parameters:
        - name: format
          in: query
          schema: {type: string, enum: [json, csv], default: json}
        - name: step_m
          in: query
          description: |
            Thin the series to samples at least this much chute length apart
            (by `s_m`); the first and last samples are always kept.
          schema: {type: number, minimum: 0.001, maximum: 10000}
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The series.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Series'}
            text/csv:
              schema:
                type: string
                description: A header line with the column names, then one line per sample.
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/simulations/{id}/design:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - $ref: '#/components/parameters/DesignResolved'
    get:
      tags: [simulations]
      operationId: getSimulationDesign
      summary: The design a job was submitted with, as posted (its bytes), or resolved.
      security: [{}, {bearerAuth: []}]
      responses:
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The design.
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/Design'
                  - {$ref: '#/components/schemas/ResolvedDesign'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/checks:
    post:
      tags: [checks]
      operationId: submitCheck
      summary: Submit an acceptance check over the rider population.
      description: |
        The same life cycle as a simulation: validated at once (the command
        line's `slidecheck check` validation and messages), `202` with the job
        and its `Location`, deduplicated by content hash (`reused: true`),
        `?wait=S` for one-call use. By default 27 rides (child, adult, heavy ×
        friction 0.05, 0.08, 0.12 × push-off 0, 1, 2 m/s); at most
        `max_check_rides` rides (10 000 by default) and `check_wall_time_s` of
        wall time (300 s by default), else the job fails with
        `wall-time-exceeded`. `progress` is the fraction of rides done.
      security: [{}, {bearerAuth: []}]
      parameters:
        - $ref: '#/components/parameters/Wait'
        - $ref: '#/components/parameters/CsvName'
        - $ref: '#/components/parameters/CsvTubeRadius'
        - $ref: '#/components/parameters/CsvOpenAngle'
        - $ref: '#/components/parameters/CsvFriction'
        - $ref: '#/components/parameters/CsvWaterFlow'
        - $ref: '#/components/parameters/CsvSmoothing'
        - $ref: '#/components/parameters/CsvUnits'
        - $ref: '#/components/parameters/CsvUpAxis'
        - $ref: '#/components/parameters/CsvModel'
        - $ref: '#/components/parameters/CsvRuleSet'
      requestBody:
        required: true
        content:
          text/csv:
            schema:
              type: string
              description: 'A CAD centreline, `x,y,z` per line, as for `POST /api/v1/geometry`; the design fields and options in the query. The job''s design (`/design`) is the design read.'
          application/json:
            schema: {$ref: '#/components/schemas/CheckRequest'}
            examples:
              short:
                summary: A short tube, three riders at one friction and push-off.
                value: {design: {name: Short tube, start: {position_m: [0, 0, 6], heading_deg: 0, slope_deg: -12}, elements: [{type: straight, length_m: 10}, {type: bend, bend_radius_m: 5, angle_deg: 60, turn_deg: 0}, {type: straight, length_m: 8}]}, options: {friction: [0.08], start_speed_mps: [1]}}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The check ended within `?wait=S`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CheckJob'}
          links:
            GetCheck:
              operationId: getCheck
              parameters: {id: '$response.body#/id'}
            GetReport:
              operationId: getCheckReport
              parameters: {id: '$response.body#/id'}
            GetDesign:
              operationId: getCheckDesign
              parameters: {id: '$response.body#/id'}
            CancelCheck:
              operationId: cancelCheck
              parameters: {id: '$response.body#/id'}
        '202':
          description: Accepted; poll the `Location`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CheckJob'}
          links:
            GetCheck:
              operationId: getCheck
              parameters: {id: '$response.body#/id'}
            GetReport:
              operationId: getCheckReport
              parameters: {id: '$response.body#/id'}
            GetDesign:
              operationId: getCheckDesign
              parameters: {id: '$response.body#/id'}
            CancelCheck:
              operationId: cancelCheck
              parameters: {id: '$response.body#/id'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/InvalidInput'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/Unavailable'}
        default: {$ref: '#/components/responses/Internal'}
    get:
      tags: [checks]
      operationId: listChecks
      summary: Checks, newest first, filtered by design name, design hash, time and status, in pages by cursor.
      parameters:
        - $ref: '#/components/parameters/ListLimit'
        - $ref: '#/components/parameters/ListStatus'
        - $ref: '#/components/parameters/ListDesignName'
        - $ref: '#/components/parameters/ListDesignSha256'
        - $ref: '#/components/parameters/ListSince'
        - $ref: '#/components/parameters/ListUntil'
        - $ref: '#/components/parameters/ListCursor'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The checks, without their results.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CheckJobList'}
        '400': {$ref: '#/components/responses/BadRequest'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/checks/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [checks]
      operationId: getCheck
      summary: A check's status, progress (fraction of rides done) and, once done, its result.
      parameters:
        - $ref: '#/components/parameters/Wait'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The check.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CheckJob'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
    delete:
      tags: [checks]
      operationId: cancelCheck
      summary: Cancel a queued or running check (a running one stops within about one ride).
      security: [{}, {bearerAuth: []}]
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The check, now `cancelled` (also when it already was).
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/CheckJob'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/checks/{id}/report:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [checks]
      operationId: getCheckReport
      summary: The printable report of a done check.
      description: |
        One self-contained HTML page (inline CSS and SVG, no scripts, nothing
        fetched): design name and SHA-256, software version, rule set, the
        population, the verdict with its reasons, the axis coloured by the
        worst G, the envelope charts, the danger zones with their governing
        cases, the dispatch interval, the audit and every case run.
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The report.
          content:
            text/html:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/checks/{id}/design:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - $ref: '#/components/parameters/DesignResolved'
    get:
      tags: [checks]
      operationId: getCheckDesign
      summary: The design a check was submitted with, as posted (its bytes), or resolved.
      security: [{}, {bearerAuth: []}]
      responses:
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The design.
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/Design'
                  - {$ref: '#/components/schemas/ResolvedDesign'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/comparisons:
    post:
      tags: [comparisons]
      operationId: submitComparison
      summary: Submit measured runs to compare with a design (a commissioning test).
      description: |
        Measured runs (logger CSV text in `measured[].csv`, the generic
        layout or phyphox's export, docs/measured.md) placed on the chute,
        compared with the simulated ride, judged by the same rule set; with
        `comparison.calibrate`, the model's parameters fitted to them and the
        population check rerun (`comparison.recheck`, on by default then).
        The same request `slidecheck compare` builds from its flags, the same
        validation and messages: a bad file is a `422` naming
        `measured[i].csv` and, in the message, the line and column. The life
        cycle of the other jobs: `202` and the `Location`, `?wait=S`,
        deduplicated by content hash; `check_wall_time_s` of wall time.
        `progress` runs 0-0.05 comparing, to 0.65 calibrating, to 1 rechecking.
      security: [{}, {bearerAuth: []}]
      parameters:
        - $ref: '#/components/parameters/Wait'
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/ComparisonRequest'}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The comparison ended within `?wait=S`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ComparisonJob'}
        '202':
          description: Accepted; poll the `Location`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ComparisonJob'}
          links:
            GetComparison:
              operationId: getComparison
              parameters: {id: '$response.body#/id'}
            GetComparisonReport:
              operationId: getComparisonReport
              parameters: {id: '$response.body#/id'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/InvalidInput'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/Unavailable'}
        default: {$ref: '#/components/responses/Internal'}
    get:
      tags: [comparisons]
      operationId: listComparisons
      summary: Comparisons, newest first, filtered by design name, design hash, time and status, in pages by cursor.
      parameters:
        - $ref: '#/components/parameters/ListLimit'
        - $ref: '#/components/parameters/ListStatus'
        - $ref: '#/components/parameters/ListDesignName'
        - $ref: '#/components/parameters/ListDesignSha256'
        - $ref: '#/components/parameters/ListSince'
        - $ref: '#/components/parameters/ListUntil'
        - $ref: '#/components/parameters/ListCursor'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The comparisons, without their results.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ComparisonJobList'}
        '400': {$ref: '#/components/responses/BadRequest'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/comparisons/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [comparisons]
      operationId: getComparison
      summary: A comparison's status, progress and, once done, its result.
      parameters:
        - $ref: '#/components/parameters/Wait'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The comparison.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ComparisonJob'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
    delete:
      tags: [comparisons]
      operationId: cancelComparison
      summary: Cancel a queued or running comparison.
      security: [{}, {bearerAuth: []}]
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The comparison, now `cancelled` (also when it already was).
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ComparisonJob'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/comparisons/{id}/report:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [comparisons]
      operationId: getComparisonReport
      summary: The printable report of a done comparison.
      description: |
        One self-contained HTML page: with a recheck, the calibrated check's
        report with the section "Measured against design" after its rule
        table; without, that section alone: per run the verdict on the
        measurement, the alignment and tilt, the misfit table and measured
        on simulated |G| along the chute; the calibration; the check before
        and after.
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The report.
          content:
            text/html:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/comparisons/{id}/design:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - $ref: '#/components/parameters/DesignResolved'
    get:
      tags: [comparisons]
      operationId: getComparisonDesign
      summary: The design a comparison was submitted with, as posted (its bytes), or resolved.
      security: [{}, {bearerAuth: []}]
      responses:
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The design.
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/Design'
                  - {$ref: '#/components/schemas/ResolvedDesign'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/diffs:
    post:
      tags: [diffs]
      operationId: submitDiff
      summary: Submit two revisions of a design to compare.
      description: |
        `design` is the new revision, `old_design` the old. The two axes are
        compared by their shape along the chute (slope, curvature, bank,
        tube radius and opening, every `geometry.sample_m`), aligned so that
        a stretch moved along the chute is found as moved, not as removed
        and added: `geometry.changed` lists the stretches that differ (from-to
        in both chute lengths, what differs, the largest displacement),
        `geometry.moved` those of the same shape that now lie elsewhere. With
        `"check": true` both are checked with the same `options` (a check's)
        and compared rule by rule (worst value and margin in both), zone by
        zone (appeared, disappeared, moved, unchanged; the old zone carried to
        the new chute by the alignment) and by verdict. The same request
        `slidecheck diff OLD NEW [--check]` builds; the life cycle of the
        other jobs: `202` and the `Location`, `?wait=S`, deduplicated by
        content hash, `check_wall_time_s` of wall time, the caps of a check on
        each design's population.
      security: [{}, {bearerAuth: []}]
      parameters:
        - $ref: '#/components/parameters/Wait'
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/DiffRequest'}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The diff ended within `?wait=S`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DiffJob'}
        '202':
          description: Accepted; poll the `Location`.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DiffJob'}
          links:
            GetDiff:
              operationId: getDiff
              parameters: {id: '$response.body#/id'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/InvalidInput'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/Unavailable'}
        default: {$ref: '#/components/responses/Internal'}
    get:
      tags: [diffs]
      operationId: listDiffs
      summary: Diffs, newest first, filtered by design name, design hash, time and status, in pages by cursor.
      parameters:
        - $ref: '#/components/parameters/ListLimit'
        - $ref: '#/components/parameters/ListStatus'
        - $ref: '#/components/parameters/ListDesignName'
        - $ref: '#/components/parameters/ListDesignSha256'
        - $ref: '#/components/parameters/ListSince'
        - $ref: '#/components/parameters/ListUntil'
        - $ref: '#/components/parameters/ListCursor'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The diffs, without their results.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DiffJobList'}
        '400': {$ref: '#/components/responses/BadRequest'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/diffs/{id}:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [diffs]
      operationId: getDiff
      summary: A diff's status, progress and, once done, its result.
      parameters:
        - $ref: '#/components/parameters/Wait'
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The diff.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DiffJob'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
    delete:
      tags: [diffs]
      operationId: cancelDiff
      summary: Cancel a queued or running diff.
      security: [{}, {bearerAuth: []}]
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The diff, now `cancelled` (also when it already was).
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DiffJob'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/diffs/{id}/report:
    parameters:
      - $ref: '#/components/parameters/JobId'
    get:
      tags: [diffs]
      operationId: getDiffReport
      summary: The printable report of a done diff.
      description: |
        One self-contained HTML page: the two designs, where the chute
        changed and what moved; when checked, the verdicts, every rule's
        worst value and margin in both, the zones that appeared, disappeared
        or moved, and both designs' G along the chute on one chart.
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The report.
          content:
            text/html:
              schema: {type: string}
        '404': {$ref: '#/components/responses/NotFound'}
        '409': {$ref: '#/components/responses/Conflict'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/diffs/{id}/design:
    parameters:
      - $ref: '#/components/parameters/JobId'
      - $ref: '#/components/parameters/DesignResolved'
    get:
      tags: [diffs]
      operationId: getDiffDesign
      summary: The new design a diff was submitted with, as posted (its bytes), or resolved.
      security: [{}, {bearerAuth: []}]
      responses:
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The design.
          content:
            application/json:
              schema:
                oneOf:
                  - $ref: '#/components/schemas/Design'
                  - {$ref: '#/components/schemas/ResolvedDesign'}
        '404': {$ref: '#/components/responses/NotFound'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/geometry:
    post:
      tags: [geometry]
      operationId: previewGeometry
      summary: The validated axis sampled for drawing, and the design audit, without simulating.
      description: |
        The body is a bare design or a check's body `{"design": {..},
        "options"?: {..}}` as JSON (error paths follow the body:
        `elements[3].bend_radius_m`, or `design.elements[3].bend_radius_m`
        and `options.friction[1]`), or a CAD centreline as
        `text/csv` in UTF-8: `x,y,z` per line (commas, semicolons, tabs or
        spaces between the numbers), `#` comments and one optional header
        line, read by the same reader as `slidecheck simulate centreline.csv`.
        For CSV the query's `name`, `tube_radius_m`, `open_angle_deg`,
        `friction`, `water_flow_lps`, `smoothing_m`, `units` and `up_axis`
        are the design's fields (absent ones take the defaults of
        `GET /api/v1/defaults`; docs/cad.md), checked as in a JSON design;
        errors name the CSV line of a point (`csv line 7`), `csv` for the
        centreline as a whole, or the query field (`tube_radius_m`). With a
        JSON body they are a `400`: a JSON design carries its own.

        The audit is the one a check with the same options gives (the
        population's friction and push-off ranges, the options' model and
        `wall_margin_m`; a bare design or a CSV takes the check's defaults),
        and the samples' `friction` is what that model rides where the
        design gives none.

        For a CSV body the answer's `design` is the design that was read (the
        points with the query's fields), ready to submit to
        `/api/v1/simulations` or `/api/v1/checks`. A JSON body's answer has
        no `design`: the client holds it already.
      parameters:
        - name: step_m
          in: query
          description: Sample spacing (m); widened on long axes to at most 20 000 samples in an answer.
          schema: {type: number, minimum: 0.01, maximum: 1000, default: 0.5}
        - name: from_m
          in: query
          description: 'The start of the part of the axis answered (m, below its length; default 0). Pages the axis: give the answer''s `next_from_m`.'
          schema: {type: number, minimum: 0, maximum: 10000000}
        - name: to_m
          in: query
          description: The end of the part answered (m, above `from_m`; default and at most the axis length).
          schema: {type: number, minimum: 0, maximum: 10000000}
        - $ref: '#/components/parameters/CsvName'
        - $ref: '#/components/parameters/CsvTubeRadius'
        - $ref: '#/components/parameters/CsvOpenAngle'
        - $ref: '#/components/parameters/CsvFriction'
        - $ref: '#/components/parameters/CsvWaterFlow'
        - $ref: '#/components/parameters/CsvSmoothing'
        - $ref: '#/components/parameters/CsvUnits'
        - $ref: '#/components/parameters/CsvUpAxis'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              oneOf:
                - $ref: '#/components/schemas/Design'
                - type: object
                  required: [design]
                  additionalProperties: false
                  properties:
                    design: {$ref: '#/components/schemas/Design'}
                    options: {$ref: '#/components/schemas/CheckOptions'}
          text/csv:
            schema:
              type: string
              description: A CAD centreline, `x,y,z` per line; at least 4 points.
            examples:
              short:
                summary: A straight drop of five points, with a header.
                value: "x,y,z\n0,0,6\n2,0,5.5\n4,0,5\n6,0,4.5\n8,0,4\n"
      security: [{}, {bearerAuth: []}]
      responses:
        '401': {$ref: '#/components/responses/Unauthorized'}
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The axis, and the design read.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Geometry'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415':
          description: The body is neither JSON (`application/json`, `application/*+json`) nor `text/csv` in UTF-8.
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '422': {$ref: '#/components/responses/InvalidInput'}
        '503': {$ref: '#/components/responses/Unavailable'}
        default: {$ref: '#/components/responses/Internal'}
  /api/v1/defaults:
    get:
      tags: [defaults]
      operationId: getDefaults
      summary: The defaults, rider presets and built-in rule sets, as the service applies them.
      description: |
        What a client needs to know without retyping it: the defaults a
        design and a simulation take where they give none, the rider
        presets, the acceptance check's default grid, the built-in rule
        sets with their G limits (null for body-axis sets), every kind of
        danger zone, and the G colour scale the report draws, as data to
        apply to any limits. The same for a given build: stored by a cache
        but revalidated on every use (`Cache-Control: no-cache` and an
        `ETag`), so that a page of a new build never meets an older
        build's defaults.
      parameters:
        - name: If-None-Match
          in: header
          required: false
          description: The `ETag` of a stored answer; `304` while it is unchanged.
          schema: {type: string}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '304':
          description: The stored answer named by `If-None-Match` is unchanged.
          headers:
            ETag:
              description: The answer's entity tag.
              schema: {type: string}
            Cache-Control:
              description: '`no-cache`.'
              schema: {type: string}
        '200':
          description: The defaults.
          headers:
            ETag:
              description: The answer's entity tag (a strong tag of its text).
              schema: {type: string}
            Cache-Control:
              description: '`no-cache`: stored, revalidated on every use.'
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Defaults'}
  /api/v1/examples:
    get:
      tags: [examples]
      operationId: listExamples
      summary: The example designs shipped with the service.
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The examples.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ExampleList'}
  /api/v1/examples/{name}:
    get:
      tags: [examples]
      operationId: getExample
      summary: One example design, ready to post.
      parameters:
        - name: name
          in: path
          required: true
          schema: {type: string, examples: [family-tube]}
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The design.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Design'}
        '404': {$ref: '#/components/responses/NotFound'}
  /healthz:
    get:
      tags: [operations]
      operationId: health
      summary: Liveness and readiness, storage included.
      responses:
        '200':
          description: Serving.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
        '503':
          description: Shutting down, storage writes failing (`degraded`, a full disk among them), or storage not answering.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
  /livez:
    get:
      tags: [operations]
      operationId: live
      summary: Liveness, for a probe that restarts the service.
      description: |
        200 while the process answers, whatever storage does (a restart
        mends no disk); storage is not asked. 503 `stopping` once the
        shutdown has begun.
      responses:
        '200':
          description: The process answers.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Live'}
        '503':
          description: Shutting down.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Live'}
  /readyz:
    get:
      tags: [operations]
      operationId: ready
      summary: Readiness, for a load balancer deciding where to send requests.
      description: |
        200 `ready` when storage answers and takes writes (the workers start
        before the service listens). 503 with `status` and `detail`
        otherwise: `draining` from SIGTERM on, for `serve --drain` seconds
        while every other route still answers; `stopping` after that;
        `storage_full`, `storage_failing` or `storage_unreachable`.
      responses:
        '200':
          description: Ready for requests.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Ready'}
        '503':
          description: Not ready; `status` says why.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/NotReady'}
  /metrics:
    get:
      tags: [operations]
      operationId: metrics
      summary: Prometheus metrics (text exposition format 0.0.4).
      description: |
        `slidecheck_jobs{status}`, `slidecheck_queue_depth`,
        `slidecheck_queue_capacity`, `slidecheck_workers`,
        `slidecheck_workers_busy`, `slidecheck_jobs_finished_total{kind,status}`,
        `slidecheck_leases_lost_total{kind}` (runs stopped because another
        instance took their job over),
        `slidecheck_simulation_seconds{kind}` (histogram of job wall time),
        `slidecheck_simulated_ride_seconds_total`,
        `slidecheck_http_requests_total{method,route,status}`,
        `slidecheck_http_request_duration_seconds{method,route}` (histogram),
        `slidecheck_queue_wait_seconds{lane}` (histogram of the time from a
        job's submission to the start of its run, lane `ride` or `check`),
        `slidecheck_storage_degraded` (1 while storage writes fail), and on
        Linux the process collector's `process_cpu_seconds_total`,
        `process_resident_memory_bytes`, `process_virtual_memory_bytes`,
        `process_open_fds`, `process_max_fds`, `process_start_time_seconds`.
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The metrics.
          content:
            text/plain:
              schema: {type: string}
        default: {$ref: '#/components/responses/Internal'}
  /openapi.yaml:
    get:
      tags: [operations]
      operationId: openapi
      summary: This document.
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: The OpenAPI 3.1 document.
          content:
            application/yaml:
              schema: {type: string}
  /:
    get:
      tags: [operations]
      operationId: reviewPage
      summary: The review page (from the static directory), or a placeholder linking here.
      responses:
        '421': {$ref: '#/components/responses/HostNotAllowed'}
        '200':
          description: HTML.
          content:
            text/html:
              schema: {type: string}
components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: |
        An API key (`sck_<id>_<secret>`, from `slidecheck keys create`) in
        keys mode, or the `SLIDECHECK_API_TOKEN` token (docs/security.md).
        Not needed in open mode.
  headers:
    Location:
      description: The job's URL path.
      schema: {type: string, examples: [/api/v1/simulations/42a228e77f2863b2d1c6c2ef]}
    RetryAfter:
      description: Seconds to wait before trying again.
      schema: {type: integer, minimum: 1}
  parameters:
    ListLimit:
      name: limit
      in: query
      schema: {type: integer, minimum: 1, maximum: 200, default: 20}
    ListStatus:
      name: status
      in: query
      schema: {$ref: '#/components/schemas/JobStatus'}
    ListDesignName:
      name: design_name
      in: query
      description: Only jobs whose design's `name` is exactly this (decoded from the query; case and spaces count).
      schema: {type: string, minLength: 1, maxLength: 1000}
    ListDesignSha256:
      name: design_sha256
      in: query
      description: Only jobs whose design has this SHA-256 (hex, either case) of its canonical JSON (keys sorted, no spaces); a job's `design_sha256`, a check result's `design.sha256` and the hash its report cites.
      schema: {type: string, pattern: '^[0-9a-fA-F]{64}$'}
    ListSince:
      name: since
      in: query
      description: Only jobs created at or after this time, in milliseconds since 1970 or RFC 3339 with its offset (`2026-12-25T08:00:00Z`).
      schema: {type: string, examples: ['1798185386516', '2026-12-25T08:00:00Z']}
    ListUntil:
      name: until
      in: query
      description: Only jobs created before this time (ms since 1970 or RFC 3339); it must lie after `since`.
      schema: {type: string, examples: ['2026-12-26T00:00:00+01:00']}
    ListCursor:
      name: cursor
      in: query
      description: 'The next page: a list''s `next_cursor` as it was given (opaque). The page holds the jobs after the previous page''s last, so that pages neither repeat nor skip a job while others are submitted. `links.next` is the list''s address with every filter and this cursor.'
      schema: {type: string}
    JobId:
      name: id
      in: path
      required: true
      schema: {type: string}
    DesignResolved:
      name: resolved
      in: query
      description: 'false (the default): the design as submitted, its bytes as posted (keys in the order written). true: the resolved design, whose SHA-256 is a check''s `design_sha256.resolved`: the axis as the rides take it, every element''s or section''s cross-section after the design''s defaults, the measured friction and the vehicle where the design gives them.'
      schema: {type: boolean, default: false}
    Wait:
      name: wait
      in: query
      description: Seconds to hold the answer until the job has ended; cut to the service's cap (60 s by default).
      schema: {type: number, minimum: 0}
    CsvName:
      name: name
      in: query
      description: 'CSV body only: the design''s name (default `CAD centreline`).'
      schema: {type: string, maxLength: 200}
    CsvTubeRadius:
      name: tube_radius_m
      in: query
      description: CSV body only; the design's tube radius (m).
      schema: {type: number, exclusiveMinimum: 0, maximum: 5}
    CsvOpenAngle:
      name: open_angle_deg
      in: query
      description: CSV body only; the design's open angle (degrees; 180 is a closed tube).
      schema: {type: number, exclusiveMinimum: 0, maximum: 180}
    CsvFriction:
      name: friction
      in: query
      description: CSV body only; the design's friction coefficient.
      schema: {type: number, minimum: 0, maximum: 2}
    CsvWaterFlow:
      name: water_flow_lps
      in: query
      description: CSV body only; the design's water flow (L/s).
      schema: {type: number, minimum: 0, maximum: 2000}
    CsvSmoothing:
      name: smoothing_m
      in: query
      description: 'CSV body only; the design''s `smoothing_m` (m): the axis passes within it of every point; default the coordinates'' rounding step where the rounding could bend the curve (docs/cad.md), 0 through every point.'
      schema: {type: number, minimum: 0, maximum: 0.1}
    CsvUnits:
      name: units
      in: query
      description: CSV body only; the unit of the coordinates.
      schema: {type: string, enum: [m, mm, ft], default: m}
    CsvUpAxis:
      name: up_axis
      in: query
      description: 'CSV body only; which coordinate is up (`y` reads (x, y, z) as (x, -z, y)).'
      schema: {type: string, enum: [z, y], default: z}
    CsvModel:
      name: model
      in: query
      description: 'CSV body only: `options.model`.'
      schema: {type: string, enum: [full, seed]}
    CsvRuleSet:
      name: rule_set
      in: query
      description: 'CSV body only: `options.rule_set`.'
      schema: {type: string}
    CsvRider:
      name: rider
      in: query
      description: 'CSV body only: `options.rider`, a preset.'
      schema: {type: string}
  responses:
    BadRequest:
      description: Malformed JSON, an empty body, or an unknown or invalid query parameter.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: |
        A token or API keys are required and the request did not give a
        valid one (missing, unknown or revoked).
      headers:
        WWW-Authenticate:
          schema: {type: string, examples: ['Bearer realm="slidecheck"']}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    HostNotAllowed:
      description: The `Host` header is not on the service's allowlist (`--allowed-hosts`).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    NotFound:
      description: No such job (of this kind), example or route.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Conflict:
      description: The job is not in a state that allows this (cancel a finished job; the series or report of an unfinished one).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    RequestTimeout:
      description: The whole body did not arrive within the service's body read timeout (30 s by default, `body_read_timeout_s`).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    PayloadTooLarge:
      description: The body is over the service's limit (8 MiB by default).
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    UnsupportedMediaType:
      description: The body is not `application/json` (or `application/*+json`), nor, where the route takes it, `text/csv` in UTF-8.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    InvalidInput:
      description: The design or the options are invalid; `errors` names each failing field by its path in the body.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    QueueFull:
      description: The job queue is full.
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unavailable:
      description: The service is shutting down, or every body slot (`max_parallel_bodies`) stayed busy for the body read timeout.
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Internal:
      description: The service failed; the cause is in its log, never in the answer.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
  schemas:
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      additionalProperties: false
      properties:
        type: {type: string, description: '`urn:slidecheck:problem:<slug>`', examples: ['urn:slidecheck:problem:invalid-input']}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        errors:
          type: array
          items: {$ref: '#/components/schemas/FieldError'}
        retry_after_s: {type: integer, minimum: 1}
        instance: {type: string, description: 'This request: `urn:slidecheck:request:<id>`, the id the `x-request-id` header carries (the client''s, or one the service made), as the service''s log names it.'}
    FieldError:
      type: object
      required: [field, message]
      additionalProperties: false
      properties:
        field: {type: string, description: 'Path of the field in the body; empty for the body itself.', examples: ['design.elements[3].bend_radius_m']}
        message: {type: string}
    JobStatus:
      type: string
      enum: [queued, running, done, failed, cancelled]
    Job:
      type: object
      required: [id, kind, design_name, status, progress, created_unix_ms, started_unix_ms, finished_unix_ms, attempts, links]
      additionalProperties: false
      properties:
        id: {type: string}
        kind: {type: string, enum: [simulation]}
        design_name: {type: string, description: 'The name of the design submitted; `unnamed design` when it gives none.'}
        design_sha256: {type: [string, 'null'], description: 'SHA-256 of the submitted `design` as canonical JSON (keys sorted, no spaces), what lists filter by; null for a job stored without one (an input that no longer parses).'}
        status: {$ref: '#/components/schemas/JobStatus'}
        progress: {type: number, minimum: 0, maximum: 1, description: 'Fraction of the chute covered; for a cancelled job, what it had reached when cancelled.'}
        created_unix_ms: {type: integer}
        started_unix_ms: {type: [integer, 'null']}
        finished_unix_ms: {type: [integer, 'null']}
        attempts: {type: integer, minimum: 0, description: Runs started; a restart runs an unfinished job again.}
        reused: {type: boolean, description: Only on a submission; true when an identical earlier job was returned.}
        result: {$ref: '#/components/schemas/SimulationResult'}
        error: {$ref: '#/components/schemas/Problem'}
        links:
          type: object
          required: [self]
          additionalProperties: false
          properties:
            self: {type: string}
            series: {type: string}
            series_csv: {type: string}
    ListLinks:
      type: object
      required: [next]
      additionalProperties: false
      properties:
        next: {type: [string, 'null'], description: 'This list''s address with every filter and the next page''s cursor; null on the last page.'}
    JobList:
      type: object
      required: [jobs, limit, next_cursor, links]
      additionalProperties: false
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/Job'}
        limit: {type: integer}
        next_cursor: {type: [string, 'null'], description: The `cursor` of the next page; null on the last.}
        links: {$ref: '#/components/schemas/ListLinks'}
    CheckJob:
      type: object
      description: A check job; the fields of `Job`, with the check's result and report link.
      required: [id, kind, design_name, status, progress, created_unix_ms, started_unix_ms, finished_unix_ms, attempts, links]
      additionalProperties: false
      properties:
        id: {type: string}
        kind: {type: string, enum: [check]}
        design_name: {type: string, description: 'The name of the design submitted; `unnamed design` when it gives none.'}
        design_sha256: {type: [string, 'null'], description: 'SHA-256 of the submitted `design` as canonical JSON (keys sorted, no spaces), what lists filter by; null for a job stored without one (an input that no longer parses).'}
        status: {$ref: '#/components/schemas/JobStatus'}
        progress: {type: number, minimum: 0, maximum: 1, description: 'Fraction of the rides done; for a cancelled check, what it had reached when cancelled.'}
        created_unix_ms: {type: integer}
        started_unix_ms: {type: [integer, 'null']}
        finished_unix_ms: {type: [integer, 'null']}
        attempts: {type: integer, minimum: 0}
        reused: {type: boolean}
        result: {$ref: '#/components/schemas/CheckResult'}
        error: {$ref: '#/components/schemas/Problem'}
        links:
          type: object
          required: [self]
          additionalProperties: false
          properties:
            self: {type: string}
            report: {type: string, description: The HTML report, once done.}
    ComparisonJob:
      type: object
      description: A comparison job; the fields of `Job`, with the comparison's result and report link.
      required: [id, kind, design_name, status, progress, created_unix_ms, started_unix_ms, finished_unix_ms, attempts, links]
      additionalProperties: false
      properties:
        id: {type: string}
        kind: {type: string, enum: [comparison]}
        design_name: {type: string}
        design_sha256: {type: [string, 'null'], description: 'SHA-256 of the submitted `design` as canonical JSON (keys sorted, no spaces), what lists filter by; null for a job stored without one (an input that no longer parses).'}
        status: {$ref: '#/components/schemas/JobStatus'}
        progress: {type: number, minimum: 0, maximum: 1}
        created_unix_ms: {type: integer}
        started_unix_ms: {type: [integer, 'null']}
        finished_unix_ms: {type: [integer, 'null']}
        attempts: {type: integer, minimum: 0}
        reused: {type: boolean}
        result: {$ref: '#/components/schemas/ComparisonResult'}
        error: {$ref: '#/components/schemas/Problem'}
        links:
          type: object
          required: [self]
          additionalProperties: false
          properties:
            self: {type: string}
            report: {type: string, description: The HTML report, once done.}
    DiffJob:
      type: object
      description: A diff job; the fields of `Job`, with the diff's result and report link.
      required: [id, kind, design_name, status, progress, created_unix_ms, started_unix_ms, finished_unix_ms, attempts, links]
      additionalProperties: false
      properties:
        id: {type: string}
        kind: {type: string, enum: [diff]}
        design_name: {type: string, description: The new design's name.}
        design_sha256: {type: [string, 'null'], description: 'SHA-256 of the submitted `design` as canonical JSON (keys sorted, no spaces), what lists filter by; null for a job stored without one (an input that no longer parses).'}
        status: {$ref: '#/components/schemas/JobStatus'}
        progress: {type: number, minimum: 0, maximum: 1}
        created_unix_ms: {type: integer}
        started_unix_ms: {type: [integer, 'null']}
        finished_unix_ms: {type: [integer, 'null']}
        attempts: {type: integer, minimum: 0}
        reused: {type: boolean}
        result: {$ref: '#/components/schemas/DiffResult'}
        error: {$ref: '#/components/schemas/Problem'}
        links:
          type: object
          required: [self]
          additionalProperties: false
          properties:
            self: {type: string}
            report: {type: string, description: The HTML report, once done.}
    DiffJobList:
      type: object
      required: [jobs, limit, next_cursor, links]
      additionalProperties: false
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/DiffJob'}
        limit: {type: integer}
        next_cursor: {type: [string, 'null'], description: The `cursor` of the next page; null on the last.}
        links: {$ref: '#/components/schemas/ListLinks'}
    DiffRequest:
      type: object
      required: [design, old_design]
      additionalProperties: false
      description: docs/contract.md, "Diffs"; `slidecheck diff OLD NEW` builds the same.
      properties:
        design: {$ref: '#/components/schemas/Design'}
        old_design: {$ref: '#/components/schemas/Design'}
        check: {type: boolean, default: false, description: Check both designs with `options` and compare them rule by rule.}
        options: {$ref: '#/components/schemas/CheckOptions'}
    DiffStretch:
      type: object
      required: [old_from_m, old_to_m, new_from_m, new_to_m]
      additionalProperties: false
      properties:
        old_from_m: {type: number}
        old_to_m: {type: number}
        new_from_m: {type: number}
        new_to_m: {type: number}
        what: {type: array, items: {type: string, enum: [axis, cross_section]}}
        max_displacement_m: {type: number, minimum: 0, description: The largest distance from a point of either axis in the stretch to the other axis.}
        description: {type: string}
        shift_m: {type: number, description: How much further along the chute a moved stretch lies in the new design.}
        max_offset_m: {type: number, minimum: 0, description: The largest distance between matched points of a moved stretch.}
    DiffRuleState:
      type: object
      required: [worst, worst_at_m, margin, status]
      additionalProperties: false
      properties:
        worst: {type: [number, 'null']}
        worst_at_m: {type: [number, 'null']}
        margin: {type: [number, 'null']}
        status: {type: string, description: 'The rule table''s status (`pass`, `fail`, `warning`, ...), `absent` where the old check has no such rule.'}
    DiffVerdict:
      type: object
      required: [outcome, headline, cases_failed, cases_run]
      additionalProperties: false
      properties:
        outcome: {type: string, enum: [pass, fail, within, outside]}
        headline: {type: string}
        cases_failed: {type: integer}
        cases_run: {type: integer}
    DiffResult:
      type: object
      description: docs/contract.md, "Diffs".
      required: [model_revision, old, new, geometry, check, g_envelope]
      additionalProperties: false
      properties:
        model_revision: {type: integer, minimum: 1}
        old: {$ref: '#/components/schemas/DiffSide'}
        new: {$ref: '#/components/schemas/DiffSide'}
        geometry:
          type: object
          required: [old_length_m, new_length_m, sample_m, same_shape, changed, moved, unchanged_m]
          additionalProperties: false
          properties:
            old_length_m: {type: number}
            new_length_m: {type: number}
            sample_m: {type: number, description: The spacing the axes were compared at.}
            same_shape: {type: boolean}
            changed: {type: array, items: {$ref: '#/components/schemas/DiffStretch'}}
            moved: {type: array, items: {$ref: '#/components/schemas/DiffStretch'}}
            unchanged_m: {type: number, description: How much of the new chute has the old one's shape.}
        check:
          type: [object, 'null']
          description: Both checks compared, when `check` was asked for.
          required: [old_verdict, new_verdict, rules, zones]
          additionalProperties: false
          properties:
            old_verdict: {$ref: '#/components/schemas/DiffVerdict'}
            new_verdict: {$ref: '#/components/schemas/DiffVerdict'}
            rules:
              type: array
              items:
                type: object
                required: [rule, limit, unit, old, new, margin_change]
                additionalProperties: false
                properties:
                  rule: {type: string}
                  limit: {type: [number, 'null']}
                  unit: {type: string}
                  old: {$ref: '#/components/schemas/DiffRuleState'}
                  new: {$ref: '#/components/schemas/DiffRuleState'}
                  margin_change: {type: [number, 'null'], description: New margin minus old (positive is more room).}
            zones:
              type: array
              items:
                type: object
                required: [change, kind, rule]
                additionalProperties: false
                properties:
                  change: {type: string, enum: [appeared, disappeared, moved, unchanged]}
                  kind: {type: string}
                  rule: {type: string}
                  old_from_m: {type: [number, 'null']}
                  old_to_m: {type: [number, 'null']}
                  new_from_m: {type: [number, 'null']}
                  new_to_m: {type: [number, 'null']}
                  old_on_new_from_m: {type: [number, 'null'], description: The old zone's start carried to the new chute by the alignment.}
                  old_on_new_to_m: {type: [number, 'null']}
                  old_severity: {type: [string, 'null'], enum: [warning, fail, null]}
                  new_severity: {type: [string, 'null'], enum: [warning, fail, null]}
        g_envelope:
          type: [object, 'null']
          description: Each design's worst filtered G per bin of its envelope, along its own chute, when checked.
          required: [old_from_m, old_g_filtered, new_from_m, new_g_filtered]
          additionalProperties: false
          properties:
            old_from_m: {type: array, items: {type: number}}
            old_g_filtered: {type: array, items: {type: [number, 'null']}}
            new_from_m: {type: array, items: {type: number}}
            new_g_filtered: {type: array, items: {type: [number, 'null']}}
    DiffSide:
      type: object
      required: [name, sha256, length_m]
      additionalProperties: false
      properties:
        name: {type: string}
        sha256: {type: string, description: SHA-256 of the design as submitted.}
        length_m: {type: number}
    ComparisonJobList:
      type: object
      required: [jobs, limit, next_cursor, links]
      additionalProperties: false
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/ComparisonJob'}
        limit: {type: integer}
        next_cursor: {type: [string, 'null'], description: The `cursor` of the next page; null on the last.}
        links: {$ref: '#/components/schemas/ListLinks'}
    ComparisonRequest:
      type: object
      required: [design, measured]
      additionalProperties: false
      description: docs/measured.md; `slidecheck compare` builds the same from its flags.
      properties:
        design: {$ref: '#/components/schemas/Design'}
        options: {$ref: '#/components/schemas/Options'}
        measured:
          type: array
          minItems: 1
          maxItems: 10
          items:
            type: object
            required: [csv]
            additionalProperties: false
            properties:
              csv: {type: string, description: 'The logger file''s text: `t_s,ax_g,ay_g,az_g[,speed_mps][,gate_s_m]` (body frame), phyphox''s "Acceleration with g" export, or a Gulf Coast Data Concepts X16 logger''s file (`;Title` header, raw counts); a recording the X16 split over several files is their texts one after the other.'}
              gates_csv: {type: string, description: 'Timing gates, `gate_s_m,t_s` per line.'}
              name: {type: string}
              units: {type: string, enum: [g, mps2]}
              axes: {type: string, description: 'Body axis from sensor axis, as `x=-y,y=x,z=z`.'}
              counts_per_g: {type: number, exclusiveMinimum: 0, maximum: 32768, description: 'An X16 file''s counts per g, for a model or gain whose scale slidecheck does not know (it knows 2048 for the X16-1D and X16-5 at low gain).'}
              start_t_s: {type: number, minimum: 0, description: The start trigger on the logger's clock (s).}
              end_t_s: {type: number, minimum: 0, description: The end of the ride on the logger's clock (s).}
              rider:
                description: 'Who rode this run, where not the ride options'' rider: a preset or a rider object, as `options.rider`. Runs of several riders are calibrated together (one friction, each rider ridden with its own mass and body). Not with `mass_kg`.'
                oneOf:
                  - {type: string, enum: [adult, child, heavy, tube, double-tube, raft]}
                  - $ref: '#/components/schemas/Rider'
              mass_kg: {type: number, minimum: 20, maximum: 150, description: 'This run''s rider by mass: a body rider of that mass made from the presets, as a random population''s riders are. Not with `rider`.'}
        comparison:
          type: object
          additionalProperties: false
          properties:
            filter: {type: string, enum: [zero-phase, butterworth4], default: zero-phase}
            cutoff_hz: {type: number, minimum: 0, default: 5}
            align: {type: string, enum: [auto, trigger, gates, xcorr], default: auto}
            tilt: {type: string, enum: [auto, rest, fit, none], default: auto}
            calibrate:
              oneOf:
                - {type: boolean}
                - {type: array, items: {type: string, enum: [friction, air, water, damping]}}
            recheck: {type: boolean}
            check: {$ref: '#/components/schemas/CheckOptions'}
    ComparisonResult:
      type: object
      description: docs/contract.md, "Comparisons"; docs/measured.md.
      required: [verdict, design, rule_set, model_revision, runs]
      additionalProperties: false
      properties:
        model_revision: {type: integer, minimum: 1, description: 'The model revision that computed it: raised whenever a build would compute a different result for the same request; the service reuses a stored result only of the same revision (docs/contract.md, "Model revision").'}
        verdict:
          type: object
          required: [pass, status, runs, runs_failed, runs_inconclusive, reasons, warnings, worst_run]
          additionalProperties: false
          properties:
            pass: {type: boolean, description: Every measured run passes the rule set (false when one is inconclusive).}
            status: {type: string, enum: [pass, fail, inconclusive], description: '`fail` when a run fails the rule set, else `inconclusive` when a run''s recording cannot be of the design (`runs[].design_match`), else `pass`. `slidecheck compare` exits 0, 1 or 4.'}
            runs: {type: integer}
            runs_failed: {type: integer}
            runs_inconclusive: {type: integer}
            reasons: {type: array, items: {type: string}, description: The failing and the inconclusive runs' reasons, each prefixed with the run's name.}
            warnings: {type: array, items: {type: string}, description: 'Every run''s warnings (a recording that does not match the design, a part of the ride not judged), each prefixed with the run''s name.'}
            worst_run:
              type: [object, 'null']
              description: 'The run the verdict stands on: the worst (failing before inconclusive before passing, then the highest measured peak G).'
              required: [run, name, status, max_g, max_g_at_m]
              additionalProperties: false
              properties:
                run: {type: integer, minimum: 0, description: Its index in `runs`.}
                name: {type: string}
                status: {type: string, enum: [pass, fail, inconclusive]}
                max_g: {type: number}
                max_g_at_m: {type: number}
        design:
          type: object
          required: [name, sha256, slide_length_m]
          additionalProperties: false
          properties:
            name: {type: string}
            sha256: {type: string}
            slide_length_m: {type: number}
        rule_set: {type: object}
        runs:
          type: array
          items:
            type: object
            required: [name, rider, measurement, filter, alignment, tilt, misfit, gates, ride_time, measured, simulated, overlay, design_match]
            additionalProperties: false
            properties:
              name: {type: string}
              rider:
                type: object
                description: Who rode the run.
                required: [name, mass_kg, vehicle, from]
                additionalProperties: false
                properties:
                  name: {type: string}
                  mass_kg: {type: number}
                  vehicle: {type: string, enum: [body, tube, raft]}
                  from: {type: string, description: 'Where it was given: `measured[i].rider`, `measured[i].mass_kg`, or `options.rider` (the ride options'' rider, the default adult where they name none).'}
              measurement: {type: object, required: [layout, rows, rate_hz, duration_s, unit, unit_from, axes, axes_from, has_speed, has_gyro, gates, warnings]}
              filter: {type: object, required: [kind, cutoff_hz], properties: {kind: {type: string, enum: [zero-phase, butterworth4]}, cutoff_hz: {type: number}}}
              alignment: {type: object, required: [method, offset_s, stretch, correlation, coverage], properties: {method: {type: string, enum: [trigger, gates, xcorr]}, unplaced: {type: string, description: 'Why the method could not place the recording on this design (too short for the simulated ride, or covering less than half of it): the ride is placed at the end of the first rest instead, and the run is inconclusive.'}}}
              tilt: {type: object, required: [method, angle_deg, axis]}
              misfit:
                type: array
                items:
                  type: object
                  required: [signal, rms, max_diff, max_diff_at_m, measured_peak, measured_peak_at_m, simulated_peak, simulated_peak_at_m, peak_diff]
                  properties:
                    signal: {type: string, enum: [g, gx, gy, gz, speed_mps]}
              gates: {type: array, items: {type: object}}
              ride_time: {type: object, required: [simulated_s, measured_s]}
              measured:
                type: object
                description: 'The verdict on the measurement over the whole measured ride, from the rest before the start to the rider''s stop (docs/measured.md, "The verdict on the measurement").'
                required: [status, verdict, danger_zones, filter, not_judged, max_g, max_g_at_m, exit_speed_mps, coverage, span]
                properties:
                  status: {type: string, enum: [pass, fail, inconclusive], description: '`inconclusive`: the rules pass it but the recording cannot be of the design (`design_match`); `verdict.pass` is then false and `verdict.warnings` says why.'}
                  coverage: {type: number, minimum: 0, maximum: 1, description: 'The share of the measured ride judged; below 1 `verdict.warnings` and `span.not_covered` say which part was not and why.'}
                  span:
                    type: object
                    required: [from_t_s, to_t_s, start_by, end_by, rest_end_t_s, stop_t_s, coverage, not_covered]
                    additionalProperties: false
                    properties:
                      from_t_s: {type: number, description: The measured ride's start on the logger's clock (s).}
                      to_t_s: {type: number}
                      start_by: {type: string, enum: [rest, alignment]}
                      end_by: {type: string, enum: [stop, recording, alignment]}
                      rest_end_t_s: {type: [number, 'null']}
                      stop_t_s: {type: [number, 'null']}
                      coverage: {type: number}
                      not_covered: {type: array, items: {type: string}}
              simulated: {type: object, required: [pass, standard, rule_set, rule_set_version, reasons, warnings]}
              overlay: {type: object, required: [s_m, t_s, simulated_g, measured_g]}
              calibrated: {type: object, required: [offset_s, correlation, misfit, measured, overlay, tilt]}
              design_match:
                type: object
                description: 'Whether the recording can be of this design: the figures at the friction, within a factor of two of the design''s, that explains it best (docs/measured.md, "A recording of another slide").'
                required: [matches, design_friction, scanned_from, scanned_to, rides, best, reasons]
                additionalProperties: false
                properties:
                  matches: {type: boolean}
                  design_friction: {type: number}
                  scanned_from: {type: number}
                  scanned_to: {type: number}
                  rides: {type: integer}
                  reasons: {type: array, items: {type: string}, description: Why it cannot (empty when it can), each naming the figure and its threshold.}
                  best:
                    type: [object, 'null']
                    required: [friction, factor, exited, correlation, coverage, g_rms_g, speed_rms_mps, start_offset_s, ride_time_ratio, misses]
                    additionalProperties: false
                    properties:
                      friction: {type: number}
                      factor: {type: number}
                      exited: {type: boolean}
                      correlation: {type: number}
                      coverage: {type: number}
                      g_rms_g: {type: number}
                      speed_rms_mps: {type: [number, 'null']}
                      start_offset_s: {type: [number, 'null']}
                      ride_time_ratio: {type: [number, 'null']}
                      misses: {type: array, items: {type: string}}
        calibration:
          type: object
          required: [solver, parameters, offsets, rms_before_g, rms_after_g, residuals, evaluations, rides, correlation]
          properties:
            parameters:
              type: array
              items:
                type: object
                required: [name, unit, prior, value, sigma, identifiable]
                properties:
                  name: {type: string, enum: [friction, air, water, damping]}
                  sigma: {type: [number, 'null']}
                  identifiable: {type: boolean}
                  note: {type: string}
            scan:
              type: object
              description: Where the friction is fitted, the scan that chose the fit's start (16 frictions from 0.01 to 0.30, each run realigned to each candidate's ride).
              required: [candidates, start, rides]
              properties:
                candidates:
                  type: array
                  items:
                    type: object
                    required: [friction, rms]
                    properties:
                      friction: {type: number}
                      rms: {type: [number, 'null'], description: RMS of the fit's weighted residuals at the candidate's best placements; null where its ride could not be run or placed.}
                start: {type: number, description: The candidate the fit started from.}
                rides: {type: integer, description: Rides the scan ran (counted in `rides`).}
        recheck:
          type: object
          required: [applied, before, after, rules]
          properties:
            rules:
              type: array
              items:
                type: object
                required: [rule, unit, limit, worst_before, worst_after, margin_before, margin_after, status_before, status_after]
    CheckJobList:
      type: object
      required: [jobs, limit, next_cursor, links]
      additionalProperties: false
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/CheckJob'}
        limit: {type: integer}
        next_cursor: {type: [string, 'null'], description: The `cursor` of the next page; null on the last.}
        links: {$ref: '#/components/schemas/ListLinks'}
    CheckRequest:
      type: object
      required: [design]
      additionalProperties: false
      properties:
        design: {$ref: '#/components/schemas/Design'}
        options: {$ref: '#/components/schemas/CheckOptions'}
    CheckOptions:
      type: object
      description: |
        Named like the flags of `slidecheck check` (docs/contract.md, "The
        check"); every field optional. Give either the grid (`riders`,
        `friction`, `start_speed_mps`) or `sample`. At most 10 000 rides (the
        service may allow fewer: `max_check_rides`).
      additionalProperties: false
      properties:
        model: {type: string, enum: [seed, full], default: full, description: 'The ride model: `full` (the default), which adds to the seed''s what real slides have (air drag, flowing water, a rider who holds position, tubes and rafts), or `seed`, the seed paper''s passive three-sphere rider with no air and no water, whose results are what they always were.'}
        riders:
          type: array
          minItems: 1
          items:
            oneOf:
              - {type: string, enum: [adult, child, heavy, tube, double-tube, raft]}
              - $ref: '#/components/schemas/Rider'
        friction: {$ref: '#/components/schemas/ValueList'}
        start_speed_mps: {$ref: '#/components/schemas/ValueList'}
        sample:
          type: object
          required: [count]
          additionalProperties: false
          properties:
            count: {type: integer, minimum: 1, maximum: 10000}
            seed: {type: integer, minimum: 0}
            mass_kg: {$ref: '#/components/schemas/SampleRange'}
            friction: {$ref: '#/components/schemas/SampleRange'}
            start_speed_mps: {$ref: '#/components/schemas/SampleRange'}
        rule_set: {type: string, enum: [en1069-1, astm-f2291], default: en1069-1}
        rules_toml: {type: string, description: A rule set of your own, as TOML (instead of `rule_set`).}
        limits:
          type: object
          description: 'Limit overrides by dotted path, e.g. `{"g_never.limit_g": 4.5}`.'
          additionalProperties: {type: number}
        bin_m: {type: number, minimum: 0.05, maximum: 10, default: 0.5}
        dispatch_gap_m: {type: number, minimum: 0, maximum: 100, default: 5}
        wall_margin_m: {type: number, minimum: 0, maximum: 10, default: 0.2}
        hints:
          description: 'What would pass: for each failing zone, the design parameter that governs it searched by riding (docs/contract.md, "The check", `hints`). `true` is at most 1,000 rides; `false` or null none.'
          oneOf:
            - {type: ['boolean', 'null']}
            - type: object
              additionalProperties: false
              properties:
                max_rides: {type: integer, minimum: 1, maximum: 10000, default: 1000}
        dt_s: {type: number, minimum: 0.00001, maximum: 0.01, default: 0.002}
        g_filter_hz: {type: number, minimum: 0, maximum: 50}
        max_time_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: 120}
        start_s_m: {type: number, minimum: 0, maximum: 5000, default: 0, description: Must lie before the end of the axis.}
        sample_interval_s: {type: number, minimum: 0.001, maximum: 1, default: 0.01}
        step: {type: string, enum: [adaptive, fixed], default: adaptive, description: 'The full model''s time step: `adaptive` chooses it by its error and records every `dt_s`, `fixed` steps at `dt_s` (docs/model.md, "The time step"). The seed model''s is always fixed: `adaptive` with `model: seed` is refused.'}
    ValueList:
      description: 'A number, a list of numbers, or a range `{"from", "to", "step"}` or `{"from", "to", "count"}` (both ends included).'
      oneOf:
        - type: number
        - type: array
          minItems: 1
          items: {type: number}
        - type: object
          required: [from, to]
          additionalProperties: false
          properties:
            from: {type: number}
            to: {type: number}
            step: {type: number, exclusiveMinimum: 0}
            count: {type: integer, minimum: 1}
    SampleRange:
      type: object
      required: [from, to]
      additionalProperties: false
      properties:
        from: {type: number}
        to: {type: number}
    CheckResult:
      type: object
      description: 'The acceptance check over the population (docs/contract.md, "The check"): the `--json` output of `slidecheck check`.'
      required: [checked_at, design, design_sha256, software, rule_set, rule_table, verdict, danger_zones, audit, dispatch, settings, population_friction, cases, governing, envelope]
      properties:
        checked_at: {type: string, format: date-time, description: 'When the check ran, RFC 3339 in UTC to the second; `SOURCE_DATE_EPOCH` (seconds) pins it.'}
        design:
          type: object
          required: [name, sha256, slide_length_m, drop_m]
          properties:
            name: {type: string}
            sha256: {type: string, description: SHA-256 of the design's canonical JSON.}
            slide_length_m: {type: number}
            drop_m: {type: number}
            description: {type: [string, 'null'], description: The design's description.}
            metadata: {description: 'The design''s metadata as given (any JSON; null when absent).'}
        design_sha256:
          type: object
          required: [submitted, resolved]
          additionalProperties: false
          properties:
            submitted: {type: string, description: 'SHA-256 of the design as submitted: the file''s bytes (command line) or the `design` member''s canonical JSON (HTTP).'}
            resolved: {type: string, description: 'SHA-256 of the resolved design (the axis and cross-sections after CSV reading and defaults, as canonical JSON): one hash for one geometry, whether posted as CSV or JSON.'}
        rule_table:
          type: array
          description: One row per rule of the set, passed rules too.
          items:
            type: object
            required: [rule, requirement, limit, unit, worst, worst_at_m, case, margin, status, source, clause, confidence, basis, basis_note, changed]
            additionalProperties: false
            properties:
              rule: {type: string}
              requirement: {type: string}
              limit: {type: [number, 'null']}
              unit: {type: string}
              worst: {type: [number, 'null'], description: The worst value over all cases, in `unit`.}
              worst_at_m: {type: [number, 'null']}
              case: {type: [integer, 'null'], description: Index in `cases` (from 0; texts number cases from 1).}
              margin: {type: [number, 'null'], description: '`limit - worst`, negative where broken.'}
              status: {type: string, enum: [pass, warning, fail, exceeded, applied]}
              source: {type: string}
              clause: {type: [string, 'null']}
              confidence: {type: string}
              basis: {type: string, enum: [clause, reported, own, unstated], description: 'What kind of rule it is: a clause of the named standard read in its text, a limit a secondary source (named in `source`) reports the standard sets, not verified, the rule set''s own limit (its reasoning in `source`), or a rule file that does not say.'}
              basis_note: {type: [string, 'null'], description: The few words the verdict names the basis by.}
              changed:
                type: array
                description: 'The limits of this rule the request changed (options `limits`, `--limit`): the path, the value applied and the rule file''s.'
                items:
                  type: object
                  required: [path, value, was]
                  properties:
                    path: {type: string}
                    value: {type: number}
                    was: {type: number}
        software:
          type: object
          required: [name, version, model_revision]
          properties:
            name: {type: string}
            version: {type: string}
            model_revision: {type: integer, minimum: 1, description: 'The model revision that computed it: raised whenever a build would compute a different result for the same request; the service reuses a stored result only of the same revision (docs/contract.md, "Model revision").'}
        rule_set: {$ref: '#/components/schemas/RuleSetInfo'}
        verdict:
          type: object
          required: [pass, standard, rule_set, rule_set_version, informative, modified, cases_run, cases_failed, reasons, warnings, outcome, headline, failing_rules]
          properties:
            pass: {type: boolean, description: 'True when no ride of the population fails (for an informative set: within its envelopes, not an acceptance).'}
            outcome: {type: string, enum: [pass, fail, within, outside], description: '`pass` or `fail` for a set that judges acceptance; `within` or `outside` the envelopes of an informative set (a second opinion outside its standard''s scope), neither an acceptance. The command line exits 0, 1, 0 and 3 for them.'}
            headline: {type: string, description: 'The verdict in one sentence, naming each failing rule and what kind of limit it is (`FAIL: 1 of 9 rules, run-out speed, slidecheck''s limit (after DIN EN 1069-1:2010, not verified against EN 1069-1:2017)`); "under" an edition only where every rule is a clause of it the rule file names.'}
            failing_rules:
              type: array
              items:
                type: object
                required: [rule, label, basis, basis_text]
                properties:
                  rule: {type: string}
                  label: {type: string}
                  basis: {type: string, enum: [clause, reported, own, unstated]}
                  basis_text: {type: string}
            standard: {type: string}
            rule_set: {type: string}
            rule_set_version: {type: string}
            informative: {type: boolean}
            modified: {type: boolean}
            cases_run: {type: integer}
            cases_failed: {type: integer}
            reasons: {type: array, items: {type: string}, description: 'One line per failing zone: where, why, the governing case.'}
            warnings: {type: array, items: {type: string}}
        danger_zones:
          type: array
          description: Zones merged over the population, each with its governing (worst) case.
          items:
            allOf:
              - $ref: '#/components/schemas/DangerZone'
              - type: object
                required: [case, rider, friction, start_speed_mps, cases]
                properties:
                  case: {type: integer, description: The governing case's index in `cases`.}
                  rider: {type: string}
                  friction: {type: number}
                  start_speed_mps: {type: number}
                  cases: {type: array, items: {type: integer}}
        audit:
          type: array
          items: {$ref: '#/components/schemas/Finding'}
        dispatch:
          type: object
          required: [gap_m, interval_s, resolution_m, method]
          properties:
            gap_m: {type: number}
            interval_s: {type: [number, 'null'], description: Null when a rider who stops blocks the chute.}
            leader_case: {type: [integer, 'null']}
            follower_case: {type: [integer, 'null']}
            binding_at_m: {type: [number, 'null']}
            blocked_by_case: {type: [integer, 'null']}
            blocked_at_m: {type: [number, 'null']}
            interval_without_stops_s: {type: [number, 'null']}
            resolution_m: {type: number}
            method: {type: string}
        settings: {type: object}
        population_friction:
          type: object
          description: 'Where the population''s friction comes from and what it is (docs/contract.md, "The check"): the model''s default grid or range; the options'' own; or, where the options give none and the design''s `metadata.calibration` was written by `slidecheck compare --calibrate --write-design`, the model''s default moved so that its middle is the friction measured there (every value × measured / the model''s friction).'
          required: [from, nominal, values, range, measured, note]
          additionalProperties: false
          properties:
            from: {type: string, enum: [model default, options, design.metadata.calibration]}
            nominal: {type: number, description: 'The friction the population is spread about: the model''s own (0.06 full, 0.08 seed) for its default, the measured one for the calibration, the geometric middle √(lowest · highest) of the options'' own values (the middle of the ends where the lowest is 0).'}
            values: {type: [array, 'null'], items: {type: number}, description: A grid's friction values; null for a sample.}
            range: {oneOf: [{$ref: '#/components/schemas/SampleRange'}, {type: 'null'}], description: A sample's friction range; null for a grid.}
            measured:
              description: 'With `from` `design.metadata.calibration`: the measured friction as the block records it; else null.'
              oneOf:
                - type: 'null'
                - type: object
                  required: [value, sigma, date, recordings]
                  additionalProperties: false
                  properties:
                    value: {type: number, exclusiveMinimum: 0, maximum: 2}
                    sigma: {type: [number, 'null']}
                    date: {type: [string, 'null']}
                    recordings: {type: integer, minimum: 0}
            note: {type: [string, 'null'], description: 'Why the design''s `metadata.calibration` was not read (another writer''s, or no fitted, identifiable friction), or why its measured friction was not used (the options give the friction); else null.'}
        cases:
          type: array
          items:
            type: object
            required: [index, rider, mass_kg, friction, start_speed_mps, outcome, ride_time_s, exit_speed_mps, max_speed_mps, max_g, max_g_at_m, pass]
            properties:
              index: {type: integer}
              rider: {type: string}
              mass_kg: {type: number}
              friction: {type: number}
              start_speed_mps: {type: number}
              outcome: {type: string, enum: [exited, stalled, ejected, time_limit, diverged]}
              ride_time_s: {type: number}
              exit_speed_mps: {type: [number, 'null']}
              max_speed_mps: {type: number}
              mean_speed_mps: {type: number, description: The chute length ridden over the ride time.}
              end_s_m: {type: number, description: Where the ride ended along the chute.}
              max_g: {type: [number, 'null']}
              max_g_at_m: {type: number}
              airborne_time_s: {type: number}
              pass: {type: boolean}
              fails: {type: integer}
              warnings: {type: integer}
        governing:
          type: array
          items:
            type: object
            required: [from_m, to_m, case, peak_g]
            properties:
              from_m: {type: number}
              to_m: {type: number}
              case: {type: integer}
              peak_g: {type: number}
        envelope:
          type: object
          description: The worst case per chute bin over the population; null where no ride reached a bin.
          required: [bin_m, from_m, to_m, g_filtered, speed_mps, airborne_s, wall_angle_deg]
          properties:
            bin_m: {type: number}
            from_m: {type: array, items: {type: number}}
            to_m: {type: array, items: {type: number}}
            x_m: {type: array, items: {type: number}}
            y_m: {type: array, items: {type: number}}
            z_m: {type: array, items: {type: number}}
            g_filtered: {$ref: '#/components/schemas/EnvelopeColumn'}
            speed_mps: {$ref: '#/components/schemas/EnvelopeColumn'}
            airborne_s: {$ref: '#/components/schemas/EnvelopeColumn'}
            wall_angle_deg: {$ref: '#/components/schemas/EnvelopeColumn'}
        budget:
          type: object
          description: Full model only. The representative case's (the middle one of the population) water speed and energy budget along the chute (J, since the start), at the last sample in each bin.
          required: [case, label, s_m, water_speed_mps, energy_kinetic_j, released_potential_j, loss_air_j, loss_water_j, loss_friction_j]
          properties:
            case: {type: integer}
            label: {type: string}
            s_m: {type: array, items: {type: number}}
            water_speed_mps: {type: array, items: {type: number}}
            energy_kinetic_j: {type: array, items: {type: number}}
            released_potential_j: {type: array, items: {type: number}}
            loss_air_j: {type: array, items: {type: number}}
            loss_water_j: {type: array, items: {type: number}}
            loss_friction_j: {type: array, items: {type: number}}
        hints: {$ref: '#/components/schemas/Hints'}
    Hints:
      type: object
      description: Only when the options ask for hints. One item per failing zone, in the order of `danger_zones`.
      required: [max_rides, rides, capped, items]
      additionalProperties: false
      properties:
        max_rides: {type: integer}
        rides: {type: integer, description: 'Rides taken: the searches'' single rides and the checks run again.'}
        capped: {type: boolean, description: The cap cut a search or a check short.}
        items:
          type: array
          items:
            type: object
            required: [zone, kind, rule, from_m, to_m, case, field, element, element_from_m, element_to_m, value, needed, searched_to, finding, check_then, zone_passes_check, rides, text]
            additionalProperties: false
            properties:
              zone: {type: integer, description: The zone's index in `danger_zones`.}
              kind: {type: string}
              rule: {type: string}
              from_m: {type: number}
              to_m: {type: number}
              case: {type: integer, description: 'The governing case (its index in `cases`), the one ridden.'}
              field: {type: [string, 'null'], description: 'The design field searched, e.g. `elements[3].bend_radius_m`.'}
              element: {type: [integer, 'null']}
              element_from_m: {type: [number, 'null']}
              element_to_m: {type: [number, 'null']}
              value: {type: [number, 'null'], description: 'The field''s value in the design; for a points design the local radius.'}
              needed: {type: [number, 'null'], description: 'The smallest value found that passes; for a points design the estimate.'}
              searched_to: {type: [number, 'null']}
              finding: {type: string, enum: [passes, passes_governing_case, none_in_range, capped, estimate, no_parameter]}
              check_then:
                oneOf:
                  - {type: 'null'}
                  - type: object
                    required: [outcome, pass, failing_rules, headline]
                    additionalProperties: false
                    properties:
                      outcome: {type: string}
                      pass: {type: boolean}
                      failing_rules: {type: array, items: {type: string}}
                      headline: {type: string}
              zone_passes_check: {type: [boolean, 'null']}
              rides: {type: integer}
              text: {type: string}
    EnvelopeColumn:
      type: object
      required: [value, case]
      additionalProperties: false
      properties:
        value: {type: array, items: {type: [number, 'null']}}
        case: {type: array, items: {type: [integer, 'null']}}
    SimulationRequest:
      type: object
      required: [design]
      additionalProperties: false
      properties:
        design: {$ref: '#/components/schemas/Design'}
        options: {$ref: '#/components/schemas/Options'}
    Design:
      type: object
      description: docs/contract.md, "The design (JSON)". Exactly one of `elements` or `points`.
      additionalProperties: false
      properties:
        name: {type: string, maxLength: 200}
        description: {type: string}
        metadata: {description: 'Any JSON, kept and never read by the physics, but for a `calibration` object whose `written_by` is `slidecheck compare --calibrate --write-design`: a check whose options give no friction spreads its default about the fitted friction there (docs/contract.md, "The check"); a malformed friction entry in it is a 422 naming the field. Another writer''s `calibration` is not read.'}
        vehicle: {type: string, enum: [body, tube, raft], description: 'What the slide is built to be ridden on. A check whose options name no riders (and no sample) rides this vehicle''s presets that fit the chute: tube and double-tube, or raft; body, or absent: child, adult, heavy.'}
        tube_radius_m: {type: number, exclusiveMinimum: 0, maximum: 5}
        open_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
        friction: {type: number, minimum: 0, maximum: 2}
        water_flow_lps: {type: number, minimum: 0, maximum: 2000, description: 'L/s of water fed down the chute (full model); default by the riders'' vehicle: 25 on the body, 40 in tubes, 60 on rafts; 0 = dry.'}
        start:
          type: object
          description: The axis' first point and tangent; each field defaults (position [0, 0, 0], heading 0, slope 0).
          additionalProperties: false
          properties:
            position_m: {$ref: '#/components/schemas/Vec3'}
            heading_deg: {type: number}
            slope_deg: {type: number}
        elements:
          type: array
          minItems: 1
          maxItems: 100000
          items:
            type: object
            required: [type]
            properties:
              type: {type: string, enum: [straight, bend]}
              length_m: {type: number, exclusiveMinimum: 0}
              bend_radius_m: {type: number, exclusiveMinimum: 0}
              angle_deg: {type: number, exclusiveMinimum: 0, maximum: 360}
              turn_deg: {type: number}
              tube_radius_m: {type: number}
              open_angle_deg: {type: number}
              friction: {type: number}
              water_flow_lps: {type: number, minimum: 0, maximum: 2000}
        points:
          type: array
          minItems: 4
          maxItems: 100000
          items: {$ref: '#/components/schemas/Vec3'}
        units: {type: string, enum: [m, mm, ft], default: m, description: 'Points only: the unit of the coordinates (docs/cad.md).'}
        up_axis: {type: string, enum: [z, y], default: z, description: 'Points only: which coordinate is up; `y` reads (x, y, z) as (x, -z, y).'}
        smoothing_m: {type: number, minimum: 0, maximum: 0.1, description: 'Points only: the axis passes within this of every point (m); default the coordinates'' rounding step where the rounding could bend the curve, else 0 (through every point).'}
        sections:
          type: array
          items:
            type: object
            required: [from_m, to_m]
            additionalProperties: false
            properties:
              from_m: {type: number}
              to_m: {type: number}
              tube_radius_m: {type: number}
              open_angle_deg: {type: number}
              friction: {type: number}
              water_flow_lps: {type: number, minimum: 0, maximum: 2000}
    Vec3:
      type: array
      items: {type: number}
      minItems: 3
      maxItems: 3
    Options:
      type: object
      description: docs/contract.md, "Simulation options"; every field optional.
      additionalProperties: false
      properties:
        model: {type: string, enum: [seed, full], default: full, description: 'The ride model: `full` (the default), which adds to the seed''s what real slides have (air drag, flowing water, a rider who holds position, tubes and rafts), or `seed`, the seed paper''s passive three-sphere rider with no air and no water, whose results are what they always were.'}
        rider:
          oneOf:
            - {type: string, enum: [adult, child, heavy, tube, double-tube, raft]}
            - $ref: '#/components/schemas/Rider'
        g_filter_hz: {type: number, minimum: 0, maximum: 50, description: 'Default: the rule set''s filter cut-off (5 Hz for both built-in sets).'}
        start_s_m: {type: number, minimum: 0, maximum: 5000, default: 0, description: Must lie before the end of the axis.}
        start_speed_mps: {type: number, minimum: 0, maximum: 30, default: 1}
        dt_s: {type: number, minimum: 0.00001, maximum: 0.01, default: 0.002}
        max_time_s: {type: number, exclusiveMinimum: 0, maximum: 600, default: 120}
        friction: {type: number, minimum: 0, maximum: 2}
        sample_interval_s: {type: number, minimum: 0.001, maximum: 1, default: 0.01}
        step: {type: string, enum: [adaptive, fixed], default: adaptive, description: 'The full model''s time step: `adaptive` chooses it by its error and records every `dt_s`, `fixed` steps at `dt_s` (docs/model.md, "The time step"). The seed model''s is always fixed: `adaptive` with `model: seed` is refused.'}
        rule_set: {type: string, enum: [en1069-1, astm-f2291], default: en1069-1, description: The built-in rule set the ride is judged by.}
        rules_toml: {type: string, description: A rule set of your own, as TOML (instead of `rule_set`).}
        limits:
          type: object
          description: 'Limit overrides by dotted path, e.g. `{"g_never.limit_g": 4.5}`.'
          additionalProperties: {type: number}
    Rider:
      type: object
      required: [mass_kg, inertia_kgm2, spheres_m, sphere_radius_m]
      additionalProperties: false
      properties:
        name: {type: string}
        mass_kg: {type: number, exclusiveMinimum: 0, maximum: 500}
        inertia_kgm2: {$ref: '#/components/schemas/Vec3'}
        spheres_m:
          type: array
          minItems: 1
          maxItems: 7
          items: {$ref: '#/components/schemas/Vec3'}
        sphere_radius_m: {type: number, exclusiveMinimum: 0, maximum: 0.5}
        hull_radius_m: {type: number}
        stiffness_n_per_m: {type: number}
        damping_ns_per_m2: {type: number}
        drag_area_m2: {type: number, minimum: 0, maximum: 5, description: 'C_d·A against the air (full model); default the adult''s 0.079 m² scaled by (mass / 75 kg)^(2/3).'}
        vehicle: {type: string, enum: [body, tube, raft], default: body, description: What the rider rides on; picks the default water flow.}
        wetted_width_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: Width in the water (full model).}
        body_depth_m: {type: number, exclusiveMinimum: 0, maximum: 10, description: Deepest the body reaches under water (full model).}
        hold_torque_nm: {type: number, minimum: 0, maximum: 1000, description: 'Most effort to stay on the back (full model); default 0.5 N·m/kg on the body, 0 in a tube or on a raft.'}
        friction_factor: {type: number, minimum: 0, maximum: 5, description: 'Friction against the slide''s coefficient (full model); default 1, 0.5 in a tube, 1.25 on a raft.'}
        inflation_pressure_kpa: {type: number, exclusiveMinimum: 0, maximum: 100, description: 'A tube''s or a raft''s inflation pressure (full model; `vehicle` must be `tube` or `raft`, with at least 3 spheres): its spheres are then the inflated tube''s cross-sections round the ring, in order (docs/contract.md, "Riders"). Without it a custom vehicle touches with rigid spheres.'}
    SimulationResult:
      type: object
      description: docs/contract.md, "The result (JSON)", without the series (read it from `/series`).
      required: [summary, verdict, rule_set, danger_zones, model_revision]
      properties:
        model_revision: {type: integer, minimum: 1, description: 'The model revision that computed it: raised whenever a build would compute a different result for the same request; the service reuses a stored result only of the same revision (docs/contract.md, "Model revision").'}
        summary: {$ref: '#/components/schemas/Summary'}
        verdict: {$ref: '#/components/schemas/Verdict'}
        rule_set: {$ref: '#/components/schemas/RuleSetInfo'}
        danger_zones:
          type: array
          items: {$ref: '#/components/schemas/DangerZone'}
        points_fit: {$ref: '#/components/schemas/PointsFit'}
    PointsFit:
      type: object
      description: 'For a points design only: how the axis was fitted to the points (docs/cad.md).'
      required: [units, up_axis, rounding_step_m, smoothing_m, smoothing, max_deviation_m, max_deviation_point, hints]
      additionalProperties: false
      properties:
        units: {type: string, enum: [m, mm, ft]}
        up_axis: {type: string, enum: [z, y]}
        rounding_step_m: {type: [number, 'null'], description: 'The decimal step the coordinates were written with (m); null beyond 6 decimals.'}
        smoothing_m: {type: number, minimum: 0, description: The tolerance used (m); 0 passes through every point.}
        smoothing: {type: string, enum: [given, default, none]}
        max_deviation_m: {type: number, minimum: 0, description: 'The largest distance from a given point to the axis'' point for it (m); at most `smoothing_m`.'}
        max_deviation_point: {type: integer, minimum: 0, description: Its index in `points`.}
        hints: {type: array, items: {type: string}, description: 'Sentences for a design that looks drawn in millimetres (or metres), or upside down or reversed.'}
    RuleSetInfo:
      type: object
      description: The rule set a result was judged by, its G limits (null for body-axis sets, which judge envelopes) and the limits the request changed.
      required: [id, standard, version, title, informative, overrides, built_in]
      properties:
        built_in: {type: boolean, description: 'True for one of slidecheck''s built-in sets (with the request''s changes to its limits, if any); false for a rule file the request gave.'}
        id: {type: string}
        standard: {type: string}
        edition: {type: [string, 'null'], description: 'The standard''s edition the set applies (`EN 1069-1:2017`); `version` is the rule file''s own revision, not an edition.'}
        version: {type: string}
        title: {type: string}
        informative: {type: boolean}
        g_safe_g: {type: [number, 'null']}
        g_never_g: {type: [number, 'null']}
        max_exit_speed_mps: {type: [number, 'null'], description: 'The run-out limit (m/s); null for a body-axis set.'}
        airborne_max_s: {type: [number, 'null'], description: 'The longest flight that is only a warning (s); null for a body-axis set.'}
        rollover_max_tilt_deg: {type: [number, 'null'], description: 'The body tilt that counts as turned over (degrees); null for a body-axis set.'}
        overrides:
          type: array
          items:
            type: object
            required: [path, value, was]
            properties:
              path: {type: string}
              value: {type: number}
              was: {type: number}
    Summary:
      type: object
      required: [outcome, ride_time_s, exit_speed_mps, max_speed_mps, max_g, max_g_at_m, max_g_raw, slide_length_m, drop_m]
      properties:
        outcome: {type: string, enum: [exited, stalled, ejected, time_limit, diverged]}
        ride_time_s: {type: number}
        exit_speed_mps: {type: [number, 'null'], description: Null unless the outcome is `exited`.}
        max_speed_mps: {type: number}
        max_g: {type: number, description: Maximum of the filtered G.}
        max_g_at_m: {type: number}
        max_g_raw: {type: number}
        max_g_raw_at_m: {type: number}
        max_jerk_g_per_s: {type: number, description: 'Largest rate of change of the filtered G, either way (g/s): jerk, informative, no rule set limits it.'}
        max_jerk_at_m: {type: number}
        slide_length_m: {type: number}
        drop_m: {type: number}
        airborne_time_s: {type: number}
        max_wall_angle_deg: {type: number}
        max_s_m: {type: number}
        rider: {type: string}
        steps: {type: integer, description: 'Steps recorded, every `dt_s`.'}
        dt_s: {type: number}
        g_filter_hz: {type: number}
        step: {type: string, enum: [adaptive, fixed]}
        integration_steps: {type: integer, description: 'The integrator''s steps: `steps` with a fixed step, fewer with the adaptive one.'}
        model: {type: string, enum: [seed, full]}
        energy:
          type: object
          description: The full model's energy budget over the ride (J); absent in the seed model. start_kinetic_j + released_potential_j = end_kinetic_j + loss_air_j + loss_water_j + loss_friction_j.
          required: [start_kinetic_j, released_potential_j, end_kinetic_j, loss_air_j, loss_water_j, loss_friction_j]
          properties:
            start_kinetic_j: {type: number}
            released_potential_j: {type: number}
            end_kinetic_j: {type: number}
            loss_air_j: {type: number}
            loss_water_j: {type: number, description: Negative where the water gave the rider energy.}
            loss_friction_j: {type: number, description: 'Friction and the contacts'' damping: the rest of the balance.'}
    Verdict:
      type: object
      required: [pass, standard]
      properties:
        pass: {type: boolean}
        standard: {type: string, examples: [EN 1069-1]}
        rule_set: {type: string}
        rule_set_version: {type: string}
        reasons: {type: array, items: {type: string}}
        warnings: {type: array, items: {type: string}}
    DangerZone:
      type: object
      required: [kind, severity, from_m, to_m, t_from_s, t_to_s, peak_g, duration_s]
      properties:
        kind: {type: string, examples: [g_limit, g_duration, g_brief, airborne, ejection, stall, rollover, exit_speed]}
        severity: {type: string, enum: [warning, fail]}
        from_m: {type: number}
        to_m: {type: number}
        t_from_s: {type: number}
        t_to_s: {type: number}
        peak_g: {type: number}
        peak_at_m: {type: number}
        duration_s: {type: number}
        rule: {type: string}
        reason: {type: string}
        from_xyz_m: {$ref: '#/components/schemas/Vec3'}
        to_xyz_m: {$ref: '#/components/schemas/Vec3'}
        from_point_index: {type: integer, minimum: 0, description: 'Points designs only: the index in `points` of the point nearest along the chute to `from_m`.'}
        to_point_index: {type: integer, minimum: 0}
    Series:
      type: object
      description: One array per quantity, all of the same length; a non-finite value is null.
      required: [t_s, s_m, x_m, y_m, z_m, speed_mps, g, g_filtered, contacts]
      additionalProperties: {$ref: '#/components/schemas/Column'}
      properties:
        t_s: {$ref: '#/components/schemas/Column'}
        s_m: {$ref: '#/components/schemas/Column'}
        x_m: {$ref: '#/components/schemas/Column'}
        y_m: {$ref: '#/components/schemas/Column'}
        z_m: {$ref: '#/components/schemas/Column'}
        speed_mps: {$ref: '#/components/schemas/Column'}
        g: {$ref: '#/components/schemas/Column'}
        g_filtered: {$ref: '#/components/schemas/Column'}
        jerk_g_per_s: {$ref: '#/components/schemas/Column'}
        contacts:
          type: array
          items: {type: integer, minimum: 0}
    Column:
      type: array
      items: {type: [number, 'null']}
    ResolvedDesign:
      type: object
      description: The resolved design (`?resolved=true`); its canonical JSON's SHA-256 is `design_sha256.resolved`.
      required: [axis]
      properties:
        axis: {type: string, enum: [elements, points]}
        start: {type: object}
        elements: {type: array, items: {type: object}}
        points: {type: array}
        measured_friction: {type: number}
        vehicle: {type: string, enum: [body, tube, raft]}
    Geometry:
      type: object
      required: [name, length_m, drop_m, step_m, from_m, to_m, joints_m, joints_total, samples_at_joints, samples, audit]
      additionalProperties: false
      properties:
        name: {type: string}
        length_m: {type: number}
        drop_m: {type: number}
        step_m: {type: number, description: The spacing used.}
        from_m: {type: number, description: 'The part of the axis answered: from `?from_m`, by default 0.'}
        to_m: {type: number, description: 'To `?to_m`, by default the axis length; a page cut at 20 000 joints ends at `next_from_m`, which it does not include.'}
        joints_m: {type: array, items: {type: number}, description: 'The joints between elements (or CAD spline pieces) in the range, the first 20 000.'}
        joints_total: {type: integer, description: How many joints the range holds.}
        joints_next_from_m: {type: number, description: 'When `joints_m` was cut at 20 000: the `from_m` of the next page (the same as `next_from_m`).'}
        next_from_m: {type: number, description: 'Where the range holds more than 20 000 joints: this page ends before this chute length and the next page starts at it (`?from_m=`). The pages partition the axis: each sample and each joint is on exactly one.'}
        samples_at_joints: {type: boolean, description: 'True when the samples include every joint of the range (at most 10 000 joints); else they are evenly spaced.'}
        samples:
          type: array
          items: {$ref: '#/components/schemas/AxisSample'}
        audit:
          type: array
          description: The design audit's findings, in order along the chute.
          items: {$ref: '#/components/schemas/Finding'}
        points_fit: {$ref: '#/components/schemas/PointsFit'}
        design:
          type: object
          description: 'For a CSV body only: the design that was read (a `Design`), the points with the query''s fields; submit it as it is.'
    Finding:
      type: object
      description: One design-audit finding, located on the chute.
      required: [kind, severity, from_m, to_m, value, unit, message]
      additionalProperties: false
      properties:
        kind: {type: string, enum: [curvature_jump, self_intersection, self_proximity, rising, stall_risk, slope_profile, points_fit, points_hint]}
        severity: {type: string, enum: [info, warning]}
        from_m: {type: number}
        to_m: {type: number}
        other_from_m: {type: number, description: For self-proximity, the other part of the axis.}
        other_to_m: {type: number}
        value: {type: number, description: 'The measured value, in `unit`.'}
        unit: {type: string}
        message: {type: string}
    AxisSample:
      type: object
      required: [s_m, point_m, tangent, curvature_per_m, slope_deg, tube_radius_m, open_angle_deg, friction]
      additionalProperties: false
      properties:
        s_m: {type: number}
        point_m: {$ref: '#/components/schemas/Vec3'}
        tangent: {$ref: '#/components/schemas/Vec3'}
        curvature_per_m: {type: number}
        slope_deg: {type: number}
        tube_radius_m: {type: number}
        open_angle_deg: {type: number}
        friction: {type: number}
    ExampleList:
      type: object
      required: [examples]
      additionalProperties: false
      properties:
        examples:
          type: array
          items:
            type: object
            required: [name, title, description, href]
            additionalProperties: false
            properties:
              name: {type: string}
              title: {type: [string, 'null']}
              description: {type: [string, 'null']}
              href: {type: string}
    Defaults:
      type: object
      required: [version, design, options, riders, check, default_rule_set, rule_sets, zone_kinds, colour_scale]
      additionalProperties: false
      properties:
        version: {type: string, description: The service's version.}
        design:
          type: object
          description: What a design takes where it gives none.
          required: [tube_radius_m, open_angle_deg, friction, friction_by_model]
          additionalProperties: false
          properties:
            tube_radius_m: {type: number}
            open_angle_deg: {type: number}
            friction: {type: number, description: The default model's.}
            friction_by_model:
              type: object
              required: [full, seed]
              additionalProperties: false
              properties:
                full: {type: number}
                seed: {type: number}
        options:
          type: object
          description: What a simulation takes where its `options` give none.
          required: [model, models, rider, start_speed_mps, start_s_m, dt_s, g_filter_hz, max_time_s, sample_interval_s, step, steps]
          additionalProperties: false
          properties:
            model: {type: string, enum: [full, seed]}
            models: {type: array, items: {type: string, enum: [full, seed]}}
            rider: {type: string}
            start_speed_mps: {type: number}
            start_s_m: {type: number}
            dt_s: {type: number}
            g_filter_hz: {type: number}
            max_time_s: {type: number}
            sample_interval_s: {type: number}
            step: {type: string, enum: [adaptive, fixed]}
            steps: {type: array, items: {type: string, enum: [adaptive, fixed]}}
        riders:
          type: array
          description: The rider presets.
          items:
            type: object
            required: [name, mass_kg]
            additionalProperties: false
            properties:
              name: {type: string}
              mass_kg: {type: number}
        check:
          type: object
          description: The acceptance check's default population (riders x friction x push-off speeds) and settings.
          required: [riders, friction, seed_friction, start_speed_mps, cases, bin_m, dispatch_gap_m, wall_margin_m]
          additionalProperties: false
          properties:
            riders: {type: array, items: {type: string}}
            friction: {type: array, items: {type: number}, description: The default model's friction grid.}
            seed_friction: {type: array, items: {type: number}, description: The seed model's.}
            start_speed_mps: {type: array, items: {type: number}}
            cases: {type: integer, minimum: 1}
            bin_m: {type: number}
            dispatch_gap_m: {type: number}
            wall_margin_m: {type: number}
            vehicle_riders:
              type: object
              description: 'The riders a check rides by default on a design whose `vehicle` is each key (those of them that fit its chute).'
              required: [body, tube, raft]
              additionalProperties: false
              properties:
                body: {type: array, items: {type: string}}
                tube: {type: array, items: {type: string}}
                raft: {type: array, items: {type: string}}
        default_rule_set: {type: string, description: The id of the rule set a job is judged by unless it names another.}
        rule_sets:
          type: array
          description: The built-in rule sets.
          items:
            type: object
            required: [id, standard, version, title, informative, g_safe_g, g_never_g, filter_cutoff_hz]
            additionalProperties: false
            properties:
              id: {type: string}
              standard: {type: string}
              version: {type: string}
              title: {type: string}
              informative: {type: boolean}
              g_safe_g: {type: [number, 'null'], description: Null for a body-axis set.}
              g_never_g: {type: [number, 'null'], description: Null for a body-axis set.}
              filter_cutoff_hz: {type: number, description: The low-pass cut-off the set judges G after.}
        zone_kinds:
          type: array
          description: Every kind of danger zone, so that a client shows a zone as the report does.
          items:
            type: object
            required: [kind, label, family, g_level, measure]
            additionalProperties: false
            properties:
              kind: {type: string, description: 'The `kind` of a danger zone (`g_limit`, `exit_speed`, ...).'}
              label: {type: string, description: 'The name a person reads (`exit speed`, `time limit`).'}
              family: {type: [string, 'null'], enum: [g, airborne, null], description: 'The rule family a milder or stricter form belongs to: a failing zone covers the warnings of its family over the same stretch.'}
              g_level: {type: boolean, description: 'A G level: the axis colour shows it; the markers show the others.'}
              measure:
                type: string
                enum: [peak_g, no_contact, exit_speed, duration, nothing]
                description: 'What its figures mean: `peak_g` (peak G and duration), `no_contact` (the flight''s duration), `exit_speed` (the exit speed; no G, no duration), `duration` (no G), `nothing` (the ride''s end: neither).'
        colour_scale:
          type: object
          description: |
            The continuous G colour scale of the report's axis and legend,
            for a client to colour G as the report does under any safe and
            never-exceed limits (a result's `rule_set`, overrides included).
            Places: `zero` is 0 g, `one_g` 1 g, `safe` and `never` the
            limits, `top` the top of the scale, `max(never * top_factor,
            top_min_g)`. Of `stops`, in order, keep those whose place is
            above their `only_if_above` place and below their `only_if_below`
            one (a null condition always holds). A G value is clamped to
            0..top; its colour is, per channel, linear between the kept stops
            either side and rounded to an integer (`rgb(r,g,b)`); a missing
            value takes `no_data`.
          required: [stops, top_factor, top_min_g, airborne, no_data]
          additionalProperties: false
          properties:
            stops:
              type: array
              minItems: 2
              items:
                type: object
                required: [name, rgb, at, only_if_above, only_if_below]
                additionalProperties: false
                properties:
                  name: {type: string, description: 'The colour''s name: `blue`, `green`, `yellow`, `red`, `purple`.'}
                  rgb:
                    type: array
                    items: {type: integer, minimum: 0, maximum: 255}
                    minItems: 3
                    maxItems: 3
                  at: {type: string, enum: [zero, one_g, safe, never, top], description: 'Its place: 0 g, 1 g, the safe limit, the never-exceed limit, the top of the scale.'}
                  only_if_above: {type: [string, 'null'], enum: [zero, one_g, safe, never, top, null], description: 'Kept only where its place lies above this one (red only above the safe limit).'}
                  only_if_below: {type: [string, 'null'], enum: [zero, one_g, safe, never, top, null], description: 'Kept only where its place lies below this one (green at 1 g only below the safe limit).'}
            top_factor: {type: number, description: 'The top of the scale as a multiple of the never-exceed limit ...'}
            top_min_g: {type: number, description: '... and at least this (g).'}
            airborne: {type: string, description: 'The colour (CSS) of a stretch flown without contact: not a G level, outside the scale.'}
            no_data: {type: string, description: 'The colour (CSS) where there is no G value.'}
    Live:
      type: object
      required: [status]
      additionalProperties: false
      properties:
        status: {type: string, enum: [ok, stopping]}
    Ready:
      type: object
      required: [status, workers, queue_depth, queue_capacity]
      additionalProperties: false
      properties:
        status: {type: string, enum: [ready]}
        workers: {type: integer}
        queue_depth: {type: integer}
        queue_capacity: {type: integer}
    NotReady:
      type: object
      required: [status, detail]
      additionalProperties: false
      properties:
        status:
          type: string
          enum: [draining, stopping, storage_full, storage_failing, storage_unreachable]
        detail: {type: string}
    Health:
      type: object
      required: [status, version, workers, workers_busy, queue_depth, queue_capacity, storage]
      additionalProperties: false
      properties:
        status:
          type: string
          enum: [ok, stopping, degraded]
          description: '`degraded` (with 503) while storage writes fail; `storage` says why.'
        storage:
          type: string
          enum: [ok, full, failing]
          description: '`full`: the disk holding the data is full; `failing`: another storage fault.'
        storage_detail: {type: string, description: 'The storage error, while writes fail.'}
        version: {type: string}
        workers: {type: integer}
        workers_busy: {type: integer}
        queue_depth: {type: integer}
        queue_capacity: {type: integer}
