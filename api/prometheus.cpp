// The Prometheus text of GET /metrics (prometheus.h).
#include "prometheus.h"

#include <cstdio>
#include <utility>

namespace talus::api {

namespace {

// Lines of one exposition, each metric family with its HELP and TYPE.
class Exposition {
 public:
  void family(const std::string& name, const char* type, const std::string& help) {
    line("# HELP " + name + " " + help);
    line("# TYPE " + name + " " + type);
  }
  void sample(const std::string& name_and_labels, const std::string& value) { line(name_and_labels + " " + value); }
  void sample(const std::string& name_and_labels, std::int64_t value) { sample(name_and_labels, std::to_string(value)); }
  void sample(const std::string& name_and_labels, std::uint64_t value) { sample(name_and_labels, std::to_string(value)); }
  void sample(const std::string& name_and_labels, double value) { sample(name_and_labels, number(value)); }
  std::string text() && { return std::move(out_); }

  static std::string number(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
  }

 private:
  void line(const std::string& s) { out_ += s + "\n"; }
  std::string out_;
};

void store_families(Exposition& e, const orch::StoreStats& st) {
  e.family("talus_jobs", "gauge", "Jobs by state (every campaign).");
  for (orch::JobState s : orch::kJobStates)
    e.sample(std::string("talus_jobs{state=\"") + orch::state_name(s) + "\"}", st.jobs[s]);
  e.family("talus_queue_depth", "gauge", "Jobs waiting for a worker.");
  e.sample("talus_queue_depth", st.jobs.queued);
  e.family("talus_campaigns", "gauge", "Campaigns in the store.");
  e.sample("talus_campaigns", st.campaigns);
  e.family("talus_results", "gauge", "Stored results.");
  e.sample("talus_results", st.results);
  e.family("talus_samples_rebuilt_total", "counter",
           "Runs that found their sample's cache file corrupt (checksum, truncated, foreign) and deposited it again.");
  e.sample("talus_samples_rebuilt_total", st.samples_rebuilt);
  e.family("talus_particle_steps_total", "counter", "Simulated particle-steps (grains x steps) of the stored results.");
  e.sample("talus_particle_steps_total", st.particle_steps);
}

// A batch scheduler's tasks (Slurm): they are no worker slots of ours.
void scheduler_families(Exposition& e, const orch::SchedulerGauges& g) {
  e.family("talus_scheduler_tasks", "gauge", "Tasks submitted to the batch scheduler and not yet answered, by its state.");
  e.sample("talus_scheduler_tasks{state=\"pending\"}", std::int64_t(g.pending));
  e.sample("talus_scheduler_tasks{state=\"running\"}", std::int64_t(g.running));
  e.sample("talus_scheduler_tasks{state=\"other\"}", std::int64_t(g.submitted - g.pending - g.running));
  e.family("talus_scheduler_poll_seconds", "gauge", "Latency of the last state poll of the scheduler (squeue).");
  e.sample("talus_scheduler_poll_seconds", g.poll_seconds);
}

void backend_families(Exposition& e, const orch::Backend& backend) {
  const orch::SchedulerGauges g = backend.scheduler();
  if (g.present) scheduler_families(e, g);
  std::int64_t alive = 0, busy = 0;
  double rate = 0;
  for (const auto& s : backend.status()) {
    alive += s.pid > 0;
    busy += s.busy;
    if (s.busy) rate += s.live.rate;
  }
  const std::int64_t slots = backend.size();
  if (!g.present) {  // worker slots of our own (the local pool)
    e.family("talus_workers", "gauge", "Worker slots by state.");
    e.sample("talus_workers{state=\"busy\"}", busy);
    e.sample("talus_workers{state=\"idle\"}", alive - busy);
    e.sample("talus_workers{state=\"down\"}", slots - alive);
    e.family("talus_workers_total", "gauge", "Worker slots configured.");
    e.sample("talus_workers_total", slots);
  }
  e.family("talus_particle_steps_per_second", "gauge", "Current throughput of the busy workers.");
  e.sample("talus_particle_steps_per_second", rate);
  const orch::PoolCounters c = backend.counters();
  e.family("talus_worker_events_total", "counter", "Worker and job events since the daemon started.");
  const std::pair<const char*, std::uint64_t> events[] = {
      {"spawned", c.spawned}, {"spawn_failed", c.spawn_failures}, {"crashed", c.crashed}, {"hung", c.hung},
      {"retried", c.retried}, {"failed", c.failed},                {"done", c.done},       {"cancelled", c.cancelled}};
  for (const auto& [name, n] : events) e.sample(std::string("talus_worker_events_total{event=\"") + name + "\"}", n);
}

void request_families(Exposition& e, const RequestLog::Table& requests) {
  e.family("talus_http_requests_total", "counter", "HTTP requests answered, by route, method and status.");
  for (const auto& [key, s] : requests)
    for (const auto& [status, n] : s.by_status)
      e.sample("talus_http_requests_total{route=\"" + key.first + "\",method=\"" + key.second + "\",status=\"" +
                   std::to_string(status) + "\"}",
               n);
  e.family("talus_http_request_duration_seconds", "histogram", "Latency of HTTP requests, by route and method.");
  for (const auto& [key, s] : requests) {
    const std::string labels = "route=\"" + key.first + "\",method=\"" + key.second + "\"";
    for (std::size_t i = 0; i < RequestLog::kBuckets.size(); ++i)
      e.sample("talus_http_request_duration_seconds_bucket{" + labels + ",le=\"" +
                   Exposition::number(RequestLog::kBuckets[i]) + "\"}",
               s.buckets[i]);
    e.sample("talus_http_request_duration_seconds_bucket{" + labels + ",le=\"+Inf\"}", s.count);
    e.sample("talus_http_request_duration_seconds_sum{" + labels + "}", s.sum);
    e.sample("talus_http_request_duration_seconds_count{" + labels + "}", s.count);
  }
}

void connection_families(Exposition& e, const HttpCounters& http) {
  e.family("talus_http_connections_open", "gauge", "HTTP connections admitted and not yet closed.");
  e.sample("talus_http_connections_open", http.open.load());
  e.family("talus_http_connections_refused_total", "counter",
           "HTTP connections answered 503 too_many_connections, by the limit they were over "
           "(total: --http-connections, client: --http-per-client).");
  e.sample("talus_http_connections_refused_total{limit=\"total\"}", http.refused_total.load());
  e.sample("talus_http_connections_refused_total{limit=\"client\"}", http.refused_client.load());
  e.family("talus_http_request_timeouts_total", "counter",
           "HTTP requests answered 408: headers or body not in by their deadline, or no byte for the read timeout.");
  e.sample("talus_http_request_timeouts_total", http.timed_out.load());
}

}  // namespace

std::string prometheus_text(const orch::StoreStats& store, const orch::StoreHealth& health,
                            const orch::Backend* backend, const RequestLog::Table& requests,
                            const HttpCounters* http) {
  Exposition e;
  store_families(e, store);
  e.family("talus_store_writable", "gauge", "1 while the store's writes succeed, 0 from a failed one (disk full, read-only) until one succeeds.");
  e.sample("talus_store_writable", std::int64_t(health.writable ? 1 : 0));
  e.family("talus_store_write_failures_total", "counter", "Store writes that failed since talusd started.");
  e.sample("talus_store_write_failures_total", std::int64_t(health.failures));
  if (backend) backend_families(e, *backend);
  request_families(e, requests);
  if (http) connection_families(e, *http);
  return std::move(e).text();
}

}  // namespace talus::api
