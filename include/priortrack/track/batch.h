// priortrack/track/batch.h — many tracking jobs at once (`priortrack track-many`, issue 14).
//
// A manifest lists sequences, each with its observations, its prior and its outputs:
//
//   {
//     "threads": 2,                          (optional; the command line may override)
//     "sigma_e": 1.0,                        (optional default for every sequence, px; 0 = estimated)
//     "sequences": [
//       {"name": "walk11", "obs": "walk11_obs.json", "prior": "walk.model",
//        "out": "out/walk11.bvh", "report": "out/walk11.json", "sigma_e": 1.0},
//       ...
//     ]
//   }
//
// Relative paths are relative to the manifest's folder. "report" defaults to "out" with
// .report.json; "name" to the observation file's stem. Each sequence runs priortrack::track()
// (track/tracker.h) on a pool of `threads` worker threads, one sequence per worker at a time;
// a prior file used by several sequences is loaded once and shared (the tracker only reads
// it). A sequence that fails (unreadable input, an exception from the tracker, an output that
// cannot be written) is recorded with its message and does not stop the others. Outputs are
// written atomically; the summary lists every sequence in manifest order with its status.
//
// Deliberately no scheduling across machines here: for clusters, run one `priortrack track`
// (or one track-many manifest) per job with an existing engine (docs/results/scale.md: a Slurm
// job array; Dask through the Python package).
//
//   const auto manifest = priortrack::read_batch_manifest("jobs.json");
//   priortrack::BatchOptions options;
//   options.threads = 2;
//   const priortrack::BatchSummary summary = priortrack::track_many(manifest, options);
//   priortrack::write_batch_summary("summary.json", summary);
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace priortrack {

struct BatchSequence {
  std::string name;
  std::filesystem::path observations, prior, output, report;
  double sigma_e = 0.0;  ///< px; 0 = estimated from the observations (TrackerOptions::sigma_e)
};

struct BatchManifest {
  std::filesystem::path source;  ///< the manifest file (for messages)
  int threads = 0;               ///< 0: not given
  std::vector<BatchSequence> sequences;
};

/// Parses a manifest (see above). Throws ParseError naming the file and the entry for
/// malformed JSON, missing keys, wrong types or duplicate output paths.
BatchManifest read_batch_manifest(const std::filesystem::path& path);

struct BatchOptions {
  int threads = 0;  ///< worker threads; 0: the manifest's "threads", else 1
  /// False (and why, in *error) for settings out of range.
  bool IsValid(std::string* error = nullptr) const;
};

struct BatchResult {
  std::string name;
  bool ok = false;
  std::string error;      ///< why it failed (empty when ok)
  int frames = 0;
  double seconds = 0.0;   ///< tracking time of this sequence (TrackResult::seconds)
  double wall_seconds = 0.0;  ///< loading, tracking and writing
  int failed_frames = 0;
  std::filesystem::path output, report;
};

struct BatchSummary {
  std::vector<BatchResult> results;  ///< manifest order
  int threads = 1;
  double wall_seconds = 0.0;
  int succeeded() const;
  int failed() const;
  int frames() const;  ///< over the succeeded sequences
  /// frames() / wall_seconds.
  double frames_per_second() const { return wall_seconds > 0 ? frames() / wall_seconds : 0.0; }
};

/// Runs every sequence; never throws for a sequence's failure (InvalidArgument for bad options).
BatchSummary track_many(const BatchManifest& manifest, const BatchOptions& options = {});

/// JSON: threads, wall_seconds, frames_per_second, succeeded, failed, sequences[] (name, ok,
/// error, frames, seconds, wall_seconds, failed_frames, output, report), failures[] (names).
std::string batch_summary_json(const BatchSummary& summary);
void write_batch_summary(const std::filesystem::path& path, const BatchSummary& summary);

}  // namespace priortrack
