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
      description: Job id, <campaign>-<case>-<location> (e.g. c12-3-0) or, for a study's run, <study>-<run>-<location> (e.g. st4-7-0).
      schema: { type: string, pattern: "^(c|st)[1-9][0-9]*-[0-9]+-[0-9]+$" }
    StudyId:
      name: id
      in: path
      required: true
      description: Study id, e.g. st4 (studies and campaigns share one numbering).
      schema: { type: string, pattern: "^st[1-9][0-9]*$" }
    SampleKey:
      name: key
      in: path
      required: true
      description: Sample key, s and 16 lower-case hex digits (e.g. s0123456789abcdef); each job names its own (`sample`).
      schema: { type: string, pattern: "^s[0-9a-f]{16}$" }
    AlphaCri:
      name: alpha_cri
      in: query
      description: Local criterion (MODEL.md 5.3); default the campaign's criteria.alpha_cri. At most the campaign's criteria.alpha_max while it stops early (400 invalid_parameter otherwise).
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
            code: { type: string, description: "Stable code: invalid_json, invalid_campaign, invalid_study, invalid_id, invalid_parameter, not_found, wrong_kind (409: a calibration asked for an impact campaign's results, or the other way round), no_result, no_analysis, file_missing (a listed frame file not on disk), method_not_allowed, unauthorized, payload_too_large, bad_request (malformed HTTP), uri_too_long, unsupported_media_type, request_timeout (408: headers or body not in by their deadline), too_many_connections (503 with Retry-After: over --http-connections or --http-per-client), store_unavailable, internal." }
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
        fraction: { type: number, nullable: true, description: "Finished (done, failed or cancelled) over total; 1 for a study with no runs; null for a campaign while it pilots (no job planned yet)." }
        pilot: { $ref: "#/components/schemas/Progress", description: "A campaign while it pilots (fidelity mode auto) only: its pilot studies' runs, summed (each study's under GET .../fidelity)." }
    Campaign:
      type: object
      properties:
        id: { type: string }
        kind: { type: string, enum: [campaign, calibration], description: "campaign: an impact campaign (diagram, cases, ...); calibration: triaxial tests of a contact law (GET .../calibration). A calibration's cases are its search combinations, its locations its confining pressures." }
        name: { type: string }
        state: { type: string, enum: [queued, running, completed, cancelled, piloting], description: "piloting: fidelity mode auto, its pilot studies run and it has no jobs yet (GET .../fidelity)." }
        fidelity: { type: object, description: "mode (fixed | auto), state (fixed | piloting | chosen | cancelled), settings (the knobs its jobs run at; null while piloting): GET /v1/campaigns/{id}/fidelity has the evidence." }
        created: { type: number, description: "Unix time [s]." }
        updated: { type: number }
        hash: { type: string, description: "Content hash of the normalized spec; an identical spec returns the existing live campaign." }
        cases: { type: integer }
        locations: { type: integer }
        progress: { $ref: "#/components/schemas/Progress" }
        rate:
          type: object
          properties:
            particle_steps_per_s: { type: number, nullable: true, description: "While jobs run (a piloting campaign's: its pilot runs), the sum of their live rates (a job that has reported none yet counts at model_particle_steps_per_s); else the measured one." }
            measured_particle_steps_per_s: { type: number, nullable: true }
            model_particle_steps_per_s: { type: number, nullable: true, description: "The cost model's throughput of one worker slot (particle-steps per second of slot time, claim to result); null when no job is left." }
            mean_job_wall: { type: number, nullable: true, description: "Mean wall time of a done job [s]." }
        eta_seconds: { type: number, nullable: true, description: "By the cost model (orchestrator/cost_model.h): the predicted wall of every queued job and what is left of every running one (its prediction less its time since the claim), shared over the workers and at least the longest; 0 when nothing is left; null when cancelled or while the campaign pilots (eta_reason says why)." }
        eta_reason: { type: string, nullable: true, description: "Why eta_seconds is null (e.g. 'piloting: ...'); null when it is a number." }
        eta_model:
          type: object
          nullable: true
          description: "Where the ETA's constants came from; null when nothing is left."
          properties:
            source: { type: string, enum: [store, prior], description: "store: calibrated on done_jobs finished jobs; prior: none yet." }
            done_jobs: { type: integer }
            throughput: { type: string, enum: [campaign, store, prior], description: "The campaign's own done jobs, the store's, or the prior." }
        spec: { type: object, description: "The submitted spec, verbatim (GET one campaign)." }
        normalized: { type: object, description: "The spec with every default filled in (GET one campaign)." }
    CampaignCost:
      type: object
      description: "POST /v1/campaigns?dry_run=true: the predicted cost of a spec on talusd's workers, nothing stored (orchestrator/cost_model.h). A job's particle-steps = grains x fraction x run.duration / dt, its wall = particle-steps / throughput (one worker slot)."
      properties:
        dry_run: { type: boolean, enum: [true] }
        adaptive: { description: "Adaptive campaigns (else null): fewest_locations_bounce, fewest_locations_no_bounce (the fewest done locations at which a case's verdict can be significant), lowest {particle_steps, core_hours, wall_seconds, slot_seconds} (every case stopped at the smaller), expected_locations and expected {the same four} (every case at the locations it is expected to run before any result: the exact walk of the stop averaged over a Jeffreys prior on its bounce probability, as the ETA starts; null with locations.mean_tolerance), note. `total` is every location run." }
        fidelity: { description: "Fidelity mode auto only: tuned and pinned knobs, the pilot (cases, runs) and what the prediction is at (the pilot's reference, an upper bound)." }
        name: { type: string }
        hash: { type: string }
        dimension: { type: integer }
        cases: { type: integer }
        locations: { type: integer }
        jobs: { type: integer }
        workers: { type: integer, description: "talusd's worker slots." }
        threads_per_worker: { type: integer, description: "Assumed for core-hours: talusd's default, cores / workers." }
        total:
          type: object
          properties:
            particle_steps: { type: number, description: "Sum over the jobs of grains x steps." }
            core_hours: { type: number, description: "slot_seconds x threads_per_worker / 3600." }
            wall_seconds: { type: number, description: "On the workers: slot_seconds / workers, at least the longest job." }
            slot_seconds: { type: number, description: "Sum of the jobs' predicted walls." }
        per_case:
          type: array
          items:
            type: object
            properties:
              case: { type: integer }
              radius_rm: { type: number }
              thickness_rm: { type: number }
              sample: { type: string }
              jobs: { type: integer }
              grains: { type: number, description: "Of the sample: its real count when the store has runs on it, else common::estimated_grains." }
              dt: { type: number, description: "[s] MODEL.md 3 on the spec, times the ratio measured / predicted of done jobs with the same step law." }
              fraction: { type: number, description: "Of run.duration simulated (early stop)." }
              steps: { type: number }
              job_particle_steps: { type: number }
              job_wall_seconds: { type: number }
              particle_steps: { type: number, description: "The case's jobs together." }
              core_hours: { type: number }
              wall_seconds: { type: number, description: "The case alone on the workers." }
              basis:
                type: object
                description: "Where each factor came from: case, campaign or store (done jobs), spec (early stop off: the whole duration) or prior."
                properties:
                  grains: { type: string }
                  dt: { type: string }
                  fraction: { type: string }
                  throughput: { type: string }
        model:
          type: object
          properties:
            source: { type: string, enum: [store, prior], description: "store: calibrated on done_jobs finished jobs; prior: the store has none." }
            done_jobs: { type: integer }
            throughput: { type: object, properties: { particle_steps_per_s: { type: number }, basis: { type: string } } }
            priors: { type: object, description: "The priors and their sources, by dimension: throughput 8.5e6 (2D) and 3.76e6 (3D) particle-steps/s, fraction of the duration 0.31 (2D) and 0.278 (3D) with early stop (1 without), overhead and deposition per grain (README Cost model), dt and grains by formula." }
        normalized: { type: object, description: "The spec with every default filled in." }
    SlurmTask:
      type: object
      nullable: true
      description: "The Slurm task of a job's current attempt (in a job) or of one attempt (in its history); null on the local backend. Beside it, backend: slurm | local (null before a job first ran)."
      properties:
        id: { type: string, description: "<array job id>_<task index>, as squeue and scancel name it." }
        job_id: { type: string, description: "The array's Slurm job id." }
        task: { type: integer, description: "The task index in the array." }
        submitted_at: { type: number, description: "When its sbatch returned [s since the epoch]." }
        node: { type: string, nullable: true, description: "The node it ran on; null until Slurm showed one." }
        state: { type: string, nullable: true, description: "Slurm's state of the task when squeue (or sacct, once squeue forgot it) last said: PENDING, RUNNING, COMPLETED, TIMEOUT, NODE_FAIL, PREEMPTED, ...; null until seen." }
        seen_at: { type: number, nullable: true, description: "When that state was seen [s since the epoch]." }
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
      description: "schemas/campaign.schema.json (an impact campaign: only `grid` is required); or, with kind calibration, schemas/calibration.schema.json (triaxial tests of a contact law: kind and confining_pressures required)."
    StudySpec:
      type: object
      description: "schemas/study.schema.json: a base case (one campaign case, its deposition options included), axes of knobs (the fidelities time_step_factor, domain, early_stop, series_interval, dimension, mean_radius, rolling_resistance; the preparation deposition_method and seed; locations), an optional reference, design one_at_a_time (default) or grid, max_variants, analysis {metric, cost}. Examples: schemas/examples/studies/."
    Sample:
      type: object
      description: "A sample: one prepared granular layer, keyed by what determines it (dimension, medium, thickness, deposition options) and shared by every job on that key."
      properties:
        key: { type: string, description: "s and 16 hex digits." }
        dimension: { type: integer, enum: [2, 3] }
        thickness_rm: { type: number, description: "H / R_m, the target thickness." }
        medium: { type: object, description: "The medium (box, radius law, density, seed), its thickness left out." }
        runs: { type: integer, description: "Done jobs that ran on it." }
        jobs: { type: integer, description: "Jobs on it in any state, of every campaign and study." }
        first_used: { type: number, nullable: true, description: "Unix time [s] of the first done job on it; null before." }
        last_used: { type: number, nullable: true }
        prepared: { type: boolean, description: "A run has reported the sample (`sample` is not null)." }
        sample:
          type: object
          nullable: true
          description: "The engine's report of the preparation (a result's run.sample, verbatim; null until a run reported it): method (cut or count), target H and height h obtained [m], height_deviation h - H, porosity (interior), bulk_density, coordination, settle_time, steps, criterion, reused, grains, and quality {slice R_m, profile [{z_lo, z_hi, porosity, coordination, grains}] from the bottom up, top_porosity, top_layer [z_lo, z_hi], interior_porosity, surface {area, columns, mean, min, max, roughness}, floating_fraction, floating, contacts}. GET /v1/samples leaves quality.profile out."
    StudyRuns:
      type: object
      description: "The study's distinct runs (variants share identical scenes) by the state of the job that runs them; reused: runs answered by a done job already stored (same scene content), never run again."
      properties:
        total: { type: integer }
        done: { type: integer }
        running: { type: integer }
        queued: { type: integer }
        failed: { type: integer }
        cancelled: { type: integer }
        reused: { type: integer }
        fraction: { type: number }
    Study:
      type: object
      properties:
        id: { type: string }
        name: { type: string }
        state: { type: string, enum: [queued, running, completed, cancelled] }
        created: { type: number }
        updated: { type: number }
        hash: { type: string, description: "Content hash of the normalized spec; an identical spec returns the existing live study." }
        variants: { type: integer }
        runs: { $ref: "#/components/schemas/StudyRuns" }
        design: { type: string, description: "GET one study." }
        reference: { type: object, description: "The reference's knob settings (GET one study)." }
        pareto: { type: object, description: "{metric, cost, error, front: [variant ids]} of the study's own analysis metric (GET one study)." }
        boundaries: { type: object, description: "Per numeric axis: largest_passing, smallest_failing, monotonic (GET one study)." }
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
      summary: Liveness, with worker and store summary (store.writable). Never needs the token, even with --auth all.
      responses:
        "200": { description: Alive, content: { application/json: {} } }
        "503": { description: "The store cannot write (status store_unwritable, store.error and store.since: disk full, read-only), or cannot answer (the error envelope).", content: { application/json: {} } }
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
          schema: { type: string, enum: [queued, running, completed, cancelled, piloting] }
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
      summary: Submit a campaign spec or a calibration (or, with dry_run=true, predict its cost).
      description: Validated against schemas/campaign.schema.json (a body with kind calibration - schemas/calibration.schema.json, one triaxial job per search combination and confining pressure) and the semantic checks (grid sizes, job limit, distinct pressures and search values, a search needs a target, the engine's scene checks on the expanded scenes). 201 with the new campaign; 200 with the existing one when a live campaign has the same normalized content. With dry_run=true the same validation (the same 4xx), then 200 with the predicted cost (CampaignCost) and nothing stored.
      security: [{ bearer: [] }]
      parameters:
        - name: dry_run
          in: query
          schema: { type: string, enum: ["false", "true"], default: "false" }
        - name: slots
          in: query
          description: "With dry_run=true: price the campaign on this many jobs at once (e.g. a cluster's CPUs over its CPUs per task) instead of this talusd's workers or Slurm tasks at once."
          schema: { type: integer, minimum: 1, maximum: 1000000 }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/CampaignSpec" }
      responses:
        "201": { description: Created, content: { application/json: { schema: { $ref: "#/components/schemas/Campaign" } } } }
        "200":
          description: An identical campaign exists; or, with dry_run=true, the predicted cost.
          content:
            application/json:
              schema:
                oneOf:
                  - { $ref: "#/components/schemas/Campaign" }
                  - { $ref: "#/components/schemas/CampaignCost" }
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
  /v1/campaigns/{id}/fidelity:
    get:
      summary: "What the campaign's jobs run at: its fixed knobs, or in fidelity mode auto the pilot and the choice with its evidence."
      description: "mode (fixed | auto); state: fixed, piloting (the pilot studies run; settings null), chosen, cancelled (before its pilot was over); settings: the fidelity knobs every job runs at. Mode auto adds pilot (per bounding case: study id, radius_rm, thickness_rm, state, progress, link), auto (the pilot's options, defaults filled in) and, once chosen: basis (pilot: the cheapest accepted candidate; reference: none was, or the reference did not finish), pilot_cases (per bounding case: study, locations compared, outside_validity (locations where the reference left the model, compared nowhere), used), candidate (the study variant id), reason, tolerance, alpha_range ([fidelity.auto.alpha_min, criteria.alpha_max]: where case verdicts are compared), pinned (knobs the spec writes), tuned, candidates (each: id, settings, accepted, reasons, particle_steps over the pilot, cost_ratio to the reference, and per pilot case: study, status, max_f_boul_error (relative error of the mean over the pilot locations), verdicts_agree (the case verdict at every alpha_cri of alpha_range), disagree_alphas (every alpha_cri of [0, alpha_max] by 0.01 whose case verdict differs), particle_steps)."
      parameters:
        - $ref: "#/components/parameters/CampaignId"
      responses:
        "200": { description: The fidelity, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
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
        "409": { $ref: "#/components/responses/Error" }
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
        "409": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/cases/{case}/locations:
    get:
      summary: Per-location rows of a case - coordinates, state, local verdict, t', min window force, W, metrics, undefined (metric -> why it has no value: the run could not know it, or its physics did not produce it; such a metric is null), validity (schema Validity; CSV validity_flags, the flag names ';'-separated).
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
        "409": { $ref: "#/components/responses/Error" }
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
        "409": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/calibration:
    get:
      summary: A calibration's triaxial tests, Mohr-Coulomb envelopes and verdict against its target, from stored results.
      description: "Per combination of searched contact values (index, values, contact), its tests in confining-pressure order (sigma_3, job, state, error, peak_q, peak_axial_strain, peak_friction_deg, dilatancy_deg, young_modulus, porosity, max_inertial_number, sigma3_max_deviation, peak_sigma_1, peak_sigma_3, validity, in_envelope, excluded - why a test is left out of the envelope: not finished, failed, not quasi-static, sigma_3 not held, no peak), the envelope over the tests in it (circles, friction_deg_origin, friction_deg, cohesion, r2; null with no_envelope saying why), difference_deg (friction_deg_origin - target) and verdict {result: pass, fail, pending or null without a target, reason}; chosen (a search: the combination nearest the target once none is pending) and the calibration's verdict. CSV: one line per test with its combination's envelope, verdict and whether it was chosen. 409 wrong_kind for an impact campaign."
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: The calibration, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
        "409": { $ref: "#/components/responses/Error" }
  /v1/campaigns/{id}/jobs:
    get:
      summary: The jobs of a campaign (state, attempts, timings, worker, backend, Slurm task (schema SlurmTask), error).
      parameters:
        - $ref: "#/components/parameters/CampaignId"
        - name: state
          in: query
          schema: { type: string, enum: [queued, running, done, failed, cancelled] }
      responses:
        "200": { description: Jobs, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/studies:
    get:
      summary: List fidelity studies with state and run progress.
      parameters:
        - name: state
          in: query
          schema: { type: string, enum: [queued, running, completed, cancelled] }
      responses:
        "200":
          description: Studies in submission order.
          content:
            application/json:
              schema:
                type: object
                properties:
                  studies: { type: array, items: { $ref: "#/components/schemas/Study" } }
        "400": { $ref: "#/components/responses/Error" }
    post:
      summary: Submit a fidelity study.
      description: "Validated against schemas/study.schema.json and the semantic checks (unknown knob, empty axis, value out of range, an axis that changes nothing, more variants than max_variants, more distinct runs than --max-jobs, the engine's scene checks), each violation with its JSON pointer (422 invalid_study). Each distinct scene becomes one ordinary job (id <study>-<run>-<location>), unless a done job of any campaign or study has the same scene content: that result is reused. 201 with the new study; 200 with the existing one when a live study has the same normalized content."
      security: [{ bearer: [] }]
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/StudySpec" }
      responses:
        "201": { description: Created, content: { application/json: { schema: { $ref: "#/components/schemas/Study" } } } }
        "200": { description: An identical study exists, content: { application/json: { schema: { $ref: "#/components/schemas/Study" } } } }
        "400": { $ref: "#/components/responses/Error" }
        "401": { $ref: "#/components/responses/Error" }
        "413": { $ref: "#/components/responses/Error" }
        "415": { $ref: "#/components/responses/Error" }
        "422": { $ref: "#/components/responses/Error" }
  /v1/studies/{id}:
    get:
      summary: A study - spec, normalized spec, state, run progress, reference, Pareto front, stability boundaries.
      parameters:
        - $ref: "#/components/parameters/StudyId"
      responses:
        "200": { description: The study, content: { application/json: { schema: { $ref: "#/components/schemas/Study" } } } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/studies/{id}/cancel:
    post:
      summary: "Cancel: the study's queued runs are cancelled, running ones get a cancel; reused results stay."
      security: [{ bearer: [] }]
      parameters:
        - $ref: "#/components/parameters/StudyId"
      responses:
        "200": { description: The study, with `stopping` (ids of the running jobs told to stop), content: { application/json: {} } }
        "401": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/studies/{id}/variants:
    get:
      summary: Every variant against the reference, from the stored results.
      description: "Per variant: id, axis, value, status (done, failed, pending), cost (wall, core_seconds, particle_steps, steps, grains, simulated, runs), energy_drift {mean, worst}, errors per metric {mean, worst, of_mean, compared, reason} (max_f_boul, t_max_f_boul, impact_duration, max_penetration, final_penetration, rebound_velocity, amplification, r_n, r_v, r_e), verdicts (local and case agreement over alpha_cri in [0, criteria.alpha_max] by 0.01, at the study's alpha_cri and p_cri), failure {code, message, location}, pareto, scenes and their jobs. CSV: one row per variant."
      parameters:
        - $ref: "#/components/parameters/StudyId"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: The variants, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/studies/{id}/chart:
    get:
      summary: Cost against error, one point per variant, the Pareto front, failures apart, the stability boundary marked.
      description: "x: the variant's cost (log), y: its mean relative error in `metric` against the reference (log; 0 drawn at a floor one decade below the smallest error), or for metric energy_drift the worst energy drift of its runs. The Pareto front is computed for the metric and cost asked. Failed variants are drawn in a band at the top with their failure code; per numeric axis the largest passing and smallest failing values are marked."
      parameters:
        - $ref: "#/components/parameters/StudyId"
        - name: metric
          in: query
          description: "A compared metric or energy_drift; default the study's analysis.metric."
          schema: { type: string, enum: [max_f_boul, t_max_f_boul, impact_duration, max_penetration, final_penetration, rebound_velocity, amplification, r_n, r_v, r_e, energy_drift] }
        - name: cost
          in: query
          description: "Default the study's analysis.cost."
          schema: { type: string, enum: [particle_steps, core_seconds, wall, steps, grains, simulated] }
        - name: format
          in: query
          schema: { type: string, enum: [svg, json, csv], default: svg }
      responses:
        "200": { description: The chart, content: { image/svg+xml: {}, application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}:
    get:
      summary: "One run - state, sample key (GET /v1/samples/{key}), attempts and their history (each with its backend and Slurm task), backend and Slurm task (schema SlurmTask: id, node, state), error, metrics (incl. t_prime, window_forces, weight, undefined, validity), validity (schema Validity), run info (incl. early_stop_rule, the one rule that stopped it), scene, live progress."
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
  /v1/jobs/{id}/energy-propagation:
    get:
      summary: "The energy propagation of a done job whose scene asked for it (analysis.energy_propagation, MODEL.md 5.6) - the medium in crowns around the impact point, each split into its central (inside the downward cone) and lateral part; parts [{crown, part, r_in, r_out, too_small}], columns, and per frame {t, values (a row of columns per part)}. CSV: one line per frame and part. 404 no_analysis when the scene did not ask for it, no_result before the job is done."
      parameters:
        - $ref: "#/components/parameters/JobId"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: Energy by part over time, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}/force-chains:
    get:
      summary: "The force chains of a done job whose scene asked for them (analysis.force_chains, MODEL.md 5.7) - interval, theta_c_deg, theta_b_deg, dt_b, the cone under the boulder, columns (mean_sigma1, stressed, chains, chain_grains, mean_length, mean_age, cone_fraction, cone_chains, cone_spacing, buckling), per frame {t, values, chains [{id, age, grains, path}]}, chains [{id, born, last_seen, life_span, frames, longest, alive_at_end}] and buckling events [{t, chain, grains, angle_deg, change_deg}]. CSV: one line per frame (t and the columns). 404 no_analysis when the scene did not ask for it, no_result before the job is done."
      parameters:
        - $ref: "#/components/parameters/JobId"
        - name: format
          in: query
          schema: { type: string, enum: [json, csv], default: json }
      responses:
        "200": { description: Force chains over time, content: { application/json: {}, text/csv: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}/frames:
    get:
      summary: "The ParaView frames of a done job whose scene asked for them (analysis.frames) - {job, interval, bodies, reason (why no files were written, else null), frames [{t, file, bytes, href}], pvd, zip}; href, pvd (the collection, frames.pvd) and zip are the routes of the files, null when talusd serves no files (no --outputs-dir) or the engine wrote none. 404 no_analysis when the scene did not ask for them, no_result before the job is done."
      parameters:
        - $ref: "#/components/parameters/JobId"
      responses:
        "200": { description: The frames and their routes, content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}/frames/{name}:
    get:
      summary: "One file of a job's frames, as the engine wrote it - frames.pvd (the VTK collection, referring to frames/frame_NNNNN.vtp) or a listed frame by its base name (frame_00000.vtp, VTK XML PolyData). Only listed names are served - 404 not_found for any other name, file_missing (with its path) for a listed file not on disk."
      parameters:
        - $ref: "#/components/parameters/JobId"
        - name: name
          in: path
          required: true
          description: A file's base name as GET /v1/jobs/{id}/frames lists it, e.g. frames.pvd or frame_00000.vtp.
          schema: { type: string }
      responses:
        "200": { description: The file, content: { application/xml: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/jobs/{id}/frames.zip:
    get:
      summary: "Every file of a job's frames in one zip (deflated; attachment <id>-frames.zip) - frames.pvd at the root and the frames under frames/, so that the unzipped frames.pvd opens in ParaView. 404 not_found when the engine wrote no files (the reason in details), file_missing for a listed file not on disk."
      parameters:
        - $ref: "#/components/parameters/JobId"
      responses:
        "200": { description: The zip, content: { application/zip: {} } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/samples:
    get:
      summary: Every sample, in the order first asked for - what determines it, its runs and jobs, and the engine's report of its preparation without the depth profile (schema Sample).
      responses:
        "200": { description: "{samples: [Sample]}", content: { application/json: {} } }
        "400": { $ref: "#/components/responses/Error" }
  /v1/samples/{key}:
    get:
      summary: One sample (schema Sample) with the engine's full report of its preparation - method, H obtained against the target, porosity and coordination by depth slice, surface roughness, floating grains; sample null (prepared false) until a run on it reported one.
      parameters:
        - $ref: "#/components/parameters/SampleKey"
      responses:
        "200": { description: The sample, content: { application/json: { schema: { $ref: "#/components/schemas/Sample" } } } }
        "400": { $ref: "#/components/responses/Error" }
        "404": { $ref: "#/components/responses/Error" }
  /v1/workers:
    get:
      summary: "The worker slots - pid, busy, held sample, current job and its progress; on the Slurm backend the tasks in flight, each with slurm {task, state, node}."
      responses:
        "200": { description: Workers, content: { application/json: {} } }
