openapi: 3.0.3
info:
  title: talusd
  version: 0.1.0
  description: |
    The Talus daemon (SERVICE.md): campaigns of DEM boulder-impact simulations, bouncing
    occurrence diagrams and per-location statistics. Everything is JSON unless a `format` is
    asked for. Every error is `{"error": {"code", "message", "details"}}` with its status:
    400 (malformed request, id or parameter), 401 (missing or invalid bearer token on a
    mutating request, when the daemon has a token), 404 (unknown route or resource),
    405 (wrong method; the `Allow` header lists the right ones), 413 (body over the limit),
    415 (not JSON), 422 (a campaign that violates its schema or the semantic checks; every
    violation with its JSON pointer in `details.violations`), 503 (store unavailable).
    This document is served at GET /openapi.yaml and checked by a test against the routes
    the server registers.
servers:
  - url: http://127.0.0.1:8080
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    CampaignId:
      name: id
      in: path
      required: true
      description: Campaign id, e.g. c12.
      schema: { type: string, pattern: "^c[1-9][0-9]*$" }
    CaseIndex:
      name: case
      in: path
      required: true
      description: Case index (0-based, row-major over grid.boulder_radius_rm then grid.thickness_rm).
      schema: { type: integer, minimum: 0 }
    JobId:
      name: id
      in: path
      required: true
      description: Job id, <campaign>-<case>-<location>, e.g. c12-3-0.
      schema: { type: string, pattern: "^c[1-9][0-9]*-[0-9]+-[0-9]+$" }
    AlphaCri:
      name: alpha_cri
      in: query
      description: Local criterion (MODEL.md 5.3); default the campaign's criteria.alpha_cri.
      schema: { type: number, minimum: 0, maximum: 1 }
    PCri:
      name: p_cri
      in: query
      description: Global criterion; default the campaign's criteria.p_cri.
      schema: { type: number, minimum: 0, maximum: 1 }
  responses:
    Error:
      description: An error.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, details]
          properties:
            code: { type: string, description: "Stable code: invalid_json, invalid_campaign, invalid_id, invalid_parameter, not_found, no_result, method_not_allowed, unauthorized, payload_too_large, unsupported_media_type, store_unavailable, internal." }
            message: { type: string, description: "What is wrong, naming the field, parameter or id." }
            details: { type: object, description: "violations [{pointer, message}] for 422; parameter; allowed." }
    Progress:
      type: object
      properties:
        total: { type: integer }
        done: { type: integer }
        running: { type: integer }
        queued: { type: integer }
        failed: { type: integer }
        cancelled: { type: integer }
        fraction: { type: number, description: "Finished (done, failed or cancelled) over total." }
    Campaign:
      type: object
      properties:
        id: { type: string }
        name: { type: string }
        state: { type: string, enum: [queued, running, completed, cancelled] }
        created: { type: number, description: "Unix time [s]." }
        updated: { type: number }
        hash: { type: string, description: "Content hash of the normalized spec; an identical spec returns the existing live campaign." }
        cases: { type: integer }
        locations: { type: integer }
        progress: { $ref: "#/components/schemas/Progress" }
        rate:
          type: object
          properties:
            particle_steps_per_s: { type: number, nullable: true, description: "Live throughput of the running jobs, else the measured one." }
            measured_particle_steps_per_s: { type: number, nullable: true }
            mean_job_wall: { type: number, nullable: true, description: "Mean wall time of a done job [s]." }
        eta_seconds: { type: number, nullable: true, description: "Remaining jobs x mean job wall time / workers; null while unknown." }
        spec: { type: object, description: "The submitted spec, verbatim (GET one campaign)." }
        normalized: { type: object, description: "The spec with every default filled in (GET one campaign)." }
    Validity:
      type: object
      nullable: true
      description: "Where a job stands against the model's validity limits (common/validity.h): a done job from its metrics, a job failed outside_validity from its error (flag overlap, reason the message); null for other jobs."
      properties:
        ok: { type: boolean, description: "No flag." }
        flags:
          type: array
          items:
            type: object
            properties:
              name: { type: string, enum: [overlap, lateral_walls], description: "overlap: an overlap beyond the smaller radius ended the run; lateral_walls: the lateral check (L / H) t_a > T_imp of MODEL.md 5.2 failed, the side walls may be felt." }
              reason: { type: string, description: "What was measured against the limit." }
    OutsideValidity:
      type: object
      description: "A case's jobs outside the model's validity: `jobs` counts each once, `by_limit` per limit (overlap: failed outside_validity, left out of n like every failure; lateral_walls: done with the flag, counted in n)."
      properties:
        jobs: { type: integer }
        by_limit:
          type: object
          properties:
            overlap: { type: integer }
            lateral_walls: { type: integer }
    CampaignSpec:
      type: object
      description: schemas/campaign.schema.json (only `grid` is required).
paths:
  /:
    get:
      summary: The dashboard (HTML page polling the API).
      responses:
        "200": { description: HTML page, content: { text/html: {} } }
  /assets/chart.min.js:
    get:
      summary: Chart.js for the dashboard (Debian's libjs-chart.js; a stub comment when it is not installed).
      responses:
        "200": { description: JavaScript, content: { text/javascript: {} } }
  /healthz:
    get:
      summary: Liveness, with worker and store summary.
      responses:
        "200": { description: Alive, content: { application/json: {} } }
        "503": { $ref: "#/components/responses/Error" }
  /metrics:
    get:
      summary: Prometheus text metrics.
      description: talus_jobs{state}, talus_queue_depth, talus_workers{state}, talus_workers_total, talus_particle_steps_total, talus_particle_steps_per_second, talus_worker_events_total{event}, talus_http_requests_total{route,method,status}, talus_http_request_duration_seconds (histogram).
      responses:
        "200": { description: Metrics, content: { text/plain: {} } }
  /openapi.yaml:
    get:
      summary: This document.
      responses:
        "200": { description: OpenAPI 3 document, content: { application/yaml: {} } }
  /v1/campaigns:
    get:
      summary: List campaigns with state and progress.
      parameters:
        - name: state
          in: query
          schema: { type: string, enum: [queued, running, completed, cancelled] }
      responses:
        "200":
          description: Campaigns in submission order.
          content:
            application/json:
              schema:
                type: object
                properties:
                  campaigns: { type: array, items: { $ref: "#/components/schemas/Campaign" } }
        "400": { $ref: "#/components/responses/Error" }
    post:
      summary: Submit a campaign spec.
      description: Validated against schemas/campaign.schema.json and the semantic checks (grid sizes, job limit, the engine's scene checks on the expanded scenes). 201 with the new campaign; 200 with the existing one when a live campaign has the same normalized content.
      security: [{ bearer: [] }]
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CampaignSpec" }
      responses:
        "201": { description: Created, content: { application/json: { schema: { $ref: "#/components/schemas/Campaign" } } } }
        "200": { description: An identical campaign exists, content: { application/json: { schema: { $ref: "#/components/schemas/Campaign" } } } }
        "400": { $ref: "#/components/responses/Error" }
        "401": { $ref: "#/components/responses/Error" }
        "413": { $ref: "#/components/responses/Error" }
        "415": { $ref: "#/components/responses/Error" }
        "422": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}:
    get:
      summary: Spec, normalized spec, state, progress (done/running/failed/total) and ETA.
      parameters:
        - $ref: "#/components/parameters/CampaignId"
      responses:
        "200": { description: The campaign, content: { application/json: { schema: { $ref: "#/components/schemas/Campaign" } } } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/cancel:
    post:
      summary: "Cancel: stop scheduling; queued jobs are cancelled, running ones get a cancel (a campaign with nothing left to run stays completed)."
      security: [{ bearer: [] }]
      parameters:
        - $ref: "#/components/parameters/CampaignId"
      responses:
        "200": { description: The campaign, with `stopping` (ids of the running jobs told to stop), content: { application/json: {} } }
        "401": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/diagram:
    get:
      summary: Bouncing occurrence diagram for any criteria, from stored results (no rerun).
      description: "Per case n (done locations), bounced, fraction = bounced / n, verdict (bounce when fraction >= p_cri), complete, decided (the verdict can no longer change), outside_validity (schema OutsideValidity: jobs past the model's validity, by limit); the regime boundary per radius; incomplete_cases; outside_validity_cases (the cases with such jobs). SVG: R_b/R_m on x, H/R_m on y, marks, boundary, criteria in the title; a case with jobs outside validity carries an orange triangle marker (class outside-validity, counts in its tooltip), explained in the legend. CSV: the outside_validity counts as columns outside_validity, outside_validity_overlap, outside_validity_lateral_walls."
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - $ref: "#/components/parameters/AlphaCri"
        - $ref: "#/components/parameters/PCri"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv, svg], default: json }
      responses:
        "200":
          description: The diagram.
          content:
            application/json: {}
            text/csv: {}
            image/svg+xml: {}
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/cases:
    get:
      summary: One row per (R_b, H) case - bounce fraction, verdict, n/mean/s of max F_boul, rebound velocity, penetration, T_imp.
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - $ref: "#/components/parameters/AlphaCri"
        - $ref: "#/components/parameters/PCri"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: Cases, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/cases/{case}/locations:
    get:
      summary: Per-location rows of a case - coordinates, state, local verdict, t', min window force, W, metrics, undefined (metric -> why the run could not know it; such a metric is null), validity (schema Validity; CSV validity_flags, the flag names ';'-separated).
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - $ref: "#/components/parameters/CaseIndex"
        - $ref: "#/components/parameters/AlphaCri"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: Locations, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/cases/{case}/stats:
    get:
      summary: Statistics of a metric over the locations of a case (MODEL.md 5.4).
      description: n, mean, s, s/mean, Shapiro-Wilk W and p (Royston, 3 <= n <= 5000); with `reference` the CI of the difference of means, t* with k = min(n1 - 1, n2 - 1) dof, p % and whether 0 lies inside.
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - $ref: "#/components/parameters/CaseIndex"
        - name: metric
          in: query
          schema: { type: string, default: max_f_boul, enum: [max_f_boul, t_max_f_boul, t_first_contact, impact_duration, rebound_velocity, max_penetration, final_penetration, max_df_bott, amplification, wave_arrival, wave_speed, energy_drift, impulse_error, t_prime, r_n, r_t, r_v, r_e] }
        - name: reference
          in: query
          description: Reference case, `<case>` (same campaign) or `<campaign>/<case>`.
          schema: { type: string }
        - name: confidence
          in: query
          description: C of the CI (default 0.95, or the daemon's --confidence).
          schema: { type: number, exclusiveMinimum: true, minimum: 0, exclusiveMaximum: true, maximum: 1 }
      responses:
        "200": { description: Statistics, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/jobs:
    get:
      summary: The jobs of a campaign (state, attempts, timings, worker, error).
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - name: state
          in: query
          schema: { type: string, enum: [queued, running, done, failed, cancelled] }
      responses:
        "200": { description: Jobs, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}:
    get:
      summary: One run - state, attempts and their history, error, metrics (incl. t_prime, window_forces, weight, undefined, validity), validity (schema Validity), run info (incl. early_stop_rule, the one rule that stopped it), scene, live progress.
      parameters:
        - $ref: "#/components/parameters/JobId"
      responses:
        "200": { description: The job, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}/series:
    get:
      summary: The time series of a done job (columns t, F_boul, V_boul, Z_boul, F_bott, dF_bott, energies, coordination).
      parameters:
        - $ref: "#/components/parameters/JobId"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: Series, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/workers:
    get:
      summary: The worker slots - pid, busy, held sample, current job and its progress.
      responses:
        "200": { description: Workers, content: { application/json: {} } }
