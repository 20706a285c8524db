#include "priortrack/track/batch.h"

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "priortrack/core/atomic_file.h"
#include "priortrack/core/error.h"
#include "priortrack/core/json_text.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/track/observations.h"
#include "priortrack/track/prior_file.h"
#include "priortrack/track/tracker.h"

namespace priortrack {

namespace {

using json = nlohmann::json;

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

}  // namespace

BatchManifest read_batch_manifest(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw json_parse_error(text, file, e, "a JSON manifest");
  }
  if (!j.is_object()) throw ParseError(file, 1, "a JSON object with \"sequences\"", j.type_name());
  BatchManifest m;
  m.source = path;
  const std::filesystem::path base = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  double default_sigma = 0.0;
  if (j.contains("threads")) {
    if (!j["threads"].is_number_integer() || j["threads"].get<int>() < 1)
      throw ParseError(file, 0, "\"threads\": an integer >= 1", j["threads"].dump());
    m.threads = j["threads"].get<int>();
  }
  if (j.contains("sigma_e")) {
    if (!j["sigma_e"].is_number() || j["sigma_e"].get<double>() < 0)
      throw ParseError(file, 0, "\"sigma_e\": a number >= 0 (px)", j["sigma_e"].dump());
    default_sigma = j["sigma_e"].get<double>();
  }
  if (!j.contains("sequences") || !j["sequences"].is_array() || j["sequences"].empty())
    throw ParseError(file, 0, "\"sequences\": a non-empty array", j.contains("sequences") ? j["sequences"].dump() : "nothing");
  std::set<std::filesystem::path> outputs;
  std::set<std::string> names;
  for (std::size_t i = 0; i < j["sequences"].size(); ++i) {
    const json& e = j["sequences"][i];
    const std::string where = "sequences[" + std::to_string(i) + "]";
    if (!e.is_object()) throw ParseError(file, 0, where + ": an object", e.type_name());
    auto text_field = [&](const char* key, bool required) -> std::string {
      if (!e.contains(key)) {
        if (required) throw ParseError(file, 0, where + "." + key + ": a path", "nothing");
        return {};
      }
      if (!e[key].is_string() || e[key].get<std::string>().empty())
        throw ParseError(file, 0, where + "." + key + ": a non-empty string", e[key].dump());
      return e[key].get<std::string>();
    };
    BatchSequence s;
    s.observations = resolve(base, text_field("obs", true));
    s.prior = resolve(base, text_field("prior", true));
    s.output = resolve(base, text_field("out", true));
    const std::string report = text_field("report", false);
    s.report = report.empty() ? std::filesystem::path(s.output).replace_extension(".report.json") : resolve(base, report);
    const std::string name = text_field("name", false);
    s.name = name.empty() ? s.observations.stem().string() : name;
    s.sigma_e = default_sigma;
    if (e.contains("sigma_e")) {
      if (!e["sigma_e"].is_number() || e["sigma_e"].get<double>() < 0)
        throw ParseError(file, 0, where + ".sigma_e: a number >= 0 (px)", e["sigma_e"].dump());
      s.sigma_e = e["sigma_e"].get<double>();
    }
    const auto out_key = std::filesystem::weakly_canonical(s.output), report_key = std::filesystem::weakly_canonical(s.report);
    if (!outputs.insert(out_key).second || !outputs.insert(report_key).second)
      throw ParseError(file, 0, where + ": output and report paths used by no other sequence", s.output.string());
    if (!names.insert(s.name).second) throw ParseError(file, 0, where + ": a unique name", s.name);
    m.sequences.push_back(std::move(s));
  }
  return m;
}

int BatchSummary::succeeded() const {
  int n = 0;
  for (const auto& r : results) n += r.ok ? 1 : 0;
  return n;
}
int BatchSummary::failed() const { return static_cast<int>(results.size()) - succeeded(); }
int BatchSummary::frames() const {
  int n = 0;
  for (const auto& r : results) n += r.ok ? r.frames : 0;
  return n;
}

bool BatchOptions::IsValid(std::string* error) const {
  if (threads < 0) return invalid_option(error, "expected threads >= 0 (0: the manifest's), found " + std::to_string(threads));
  return true;
}

BatchSummary track_many(const BatchManifest& manifest, const BatchOptions& options) {
  if (std::string why; !options.IsValid(&why)) throw InvalidArgument("track-many: " + why);
  BatchSummary summary;
  summary.threads = options.threads > 0 ? options.threads : (manifest.threads > 0 ? manifest.threads : 1);
  const std::size_t n = manifest.sequences.size();
  summary.results.resize(n);

  // Priors shared by path; each loaded once (the first sequence that needs it loads it).
  struct PriorSlot {
    std::once_flag once;
    std::shared_ptr<const TrackingPrior> prior;
    std::string error;
  };
  std::map<std::filesystem::path, std::unique_ptr<PriorSlot>> priors;
  for (const auto& s : manifest.sequences)
    if (!priors.count(s.prior)) priors.emplace(s.prior, std::make_unique<PriorSlot>());

  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    while (true) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      const BatchSequence& s = manifest.sequences[i];
      BatchResult& r = summary.results[i];
      r.name = s.name;
      r.output = s.output;
      r.report = s.report;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        PriorSlot& slot = *priors.at(s.prior);
        std::call_once(slot.once, [&] {
          try {
            slot.prior = std::make_shared<const TrackingPrior>(load_tracking_prior(s.prior));
          } catch (const std::exception& e) {
            slot.error = e.what();
          }
        });
        if (!slot.prior) throw Error("prior " + s.prior.string() + ": " + slot.error);
        const ObservationSequence obs = read_observations(s.observations);
        TrackerOptions o;
        o.sigma_e = s.sigma_e;
        const TrackResult result = track(*slot.prior, obs, o);
        if (!s.output.parent_path().empty()) std::filesystem::create_directories(s.output.parent_path());
        if (!s.report.parent_path().empty()) std::filesystem::create_directories(s.report.parent_path());
        save_motion(s.output, result.motion);
        write_file_atomic(s.report, track_report_json(result, *slot.prior, o));
        r.frames = static_cast<int>(result.frames.size());
        r.seconds = result.seconds;
        r.failed_frames = result.failed_frames;
        r.ok = true;
      } catch (const std::exception& e) {
        r.ok = false;
        r.error = e.what();
      }
      r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  const int workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(summary.threads), n));
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

std::string batch_summary_json(const BatchSummary& summary) {
  json j;
  j["threads"] = summary.threads;
  j["wall_seconds"] = summary.wall_seconds;
  j["frames"] = summary.frames();
  j["frames_per_second"] = summary.frames_per_second();
  j["succeeded"] = summary.succeeded();
  j["failed"] = summary.failed();
  json seqs = json::array(), failures = json::array();
  for (const auto& r : summary.results) {
    seqs.push_back({{"name", r.name},
                    {"ok", r.ok},
                    {"error", r.error},
                    {"frames", r.frames},
                    {"seconds", r.seconds},
                    {"wall_seconds", r.wall_seconds},
                    {"failed_frames", r.failed_frames},
                    {"output", r.output.string()},
                    {"report", r.report.string()}});
    if (!r.ok) failures.push_back({{"name", r.name}, {"error", r.error}});
  }
  j["sequences"] = std::move(seqs);
  j["failures"] = std::move(failures);
  return j.dump(2) + "\n";
}

void write_batch_summary(const std::filesystem::path& path, const BatchSummary& summary) {
  write_file_atomic(path, batch_summary_json(summary));
}

}  // namespace priortrack
