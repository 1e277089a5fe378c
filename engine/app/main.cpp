// talus-engine: the DEM engine's command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "bench.h"
#include "stability.h"

int main(int argc, char** argv) {
  CLI::App app{"talus-engine: DEM simulations of a boulder impacting a granular layer"};
  app.require_subcommand(1);

  talus::BenchOptions bench;
  CLI::App* b = app.add_subcommand("bench", "throughput on the reference impact bed");
  b->add_option("--threads", bench.threads, "thread counts to measure, e.g. 1,2")->delimiter(',');
  b->add_option("--steps", bench.steps, "impact-phase steps per measurement")->check(CLI::PositiveNumber);
  b->add_option("--length", bench.length, "box length and width [m]")->check(CLI::PositiveNumber);
  b->add_option("--height", bench.height, "layer thickness H [m]")->check(CLI::PositiveNumber);
  b->add_option("--cache", bench.cache, "sample cache directory");
  b->add_option("--export", bench.export_dir, "write grains.txt and scene.json for the peers, then stop");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*b) return talus::run_bench(bench);
  } catch (const talus::Unstable& e) {
    std::fprintf(stderr, "error unstable: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error internal: %s\n", e.what());
    return 1;
  }
  return 0;
}
