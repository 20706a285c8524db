// priortrack track-many MANIFEST.json [--threads N] [--summary FILE] [--json] — many tracking
// jobs on a thread pool (track/batch.h): one BVH and one report per sequence; a failed
// sequence does not stop the others and is listed in the summary; exit code 1 when any failed.
#include <iostream>
#include <memory>

#include "command_registry.h"
#include "priortrack/track/batch.h"

namespace priortrack::cli {
namespace {

struct TrackManyOptions {
  std::string manifest;
  int threads = 0;
  std::string summary;
  bool json = false;
};

void run_track_many(const TrackManyOptions& o) {
  const BatchManifest manifest = read_batch_manifest(o.manifest);
  BatchOptions options;
  options.threads = o.threads;
  const BatchSummary summary = track_many(manifest, options);
  if (!o.summary.empty()) write_batch_summary(o.summary, summary);
  if (o.json) {
    std::cout << batch_summary_json(summary);
  } else {
    for (const BatchResult& r : summary.results) {
      if (r.ok)
        std::cout << r.name << ": ok, " << r.frames << " frames in " << r.seconds << " s -> " << r.output.string() << "\n";
      else
        std::cout << r.name << ": FAILED: " << r.error << "\n";
    }
    std::cout << summary.succeeded() << " of " << summary.results.size() << " sequences tracked, " << summary.frames()
              << " frames in " << summary.wall_seconds << " s (" << summary.frames_per_second() << " frames/s, "
              << summary.threads << " threads)\n";
  }
  if (summary.failed() > 0) {
    std::string names;
    for (const BatchResult& r : summary.results)
      if (!r.ok) names += (names.empty() ? "" : ", ") + r.name;
    throw CliFailure{"track-many: " + std::to_string(summary.failed()) + " sequence(s) failed: " + names, 1};
  }
}

void add_track_many(CLI::App& app) {
  auto o = std::make_shared<TrackManyOptions>();
  auto* sub = app.add_subcommand("track-many", "Track many sequences on a thread pool from a manifest (sequences, priors, outputs)");
  sub->add_option("manifest", o->manifest, "MANIFEST.json (docs: include/priortrack/track/batch.h)")->required();
  sub->add_option("--threads", o->threads, "worker threads (default: the manifest's \"threads\", else 1)")->check(CLI::NonNegativeNumber);
  sub->add_option("--summary", o->summary, "write the summary JSON here");
  sub->add_flag("--json", o->json, "print the summary JSON");
  sub->callback([o] { run_track_many(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("track-many", 75, add_track_many);
}  // namespace priortrack::cli
