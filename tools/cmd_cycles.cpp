// priortrack cycles FILE [--asf SKEL] [--json] [--key-frames k0,k1,...] — detected gait cycles.
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/error.h"
#include "priortrack/motion/cycles.h"
#include "priortrack/motion/normalize.h"

namespace priortrack::cli {
namespace {

struct CyclesOptions {
  std::string file, key_frames;
  bool json = false;
  CycleOptions detect;
  MotionInputOptions input;
};

std::vector<double> key_frames(const std::string& text) {
  const std::optional<std::vector<double>> keys = cli::parse_number_list(text);
  if (!keys) throw InvalidArgument("--key-frames: expected comma-separated frame numbers, found '" + text + "'");
  return *keys;
}

void run_cycles(const CyclesOptions& o) {
  const Motion m = o.input.load(o.file);
  CycleDetection d;
  if (!o.key_frames.empty()) {
    d.cycles = cycles_from_key_frames(key_frames(o.key_frames), m.num_frames());
    d.event_definition = "given key frames";
    d.confidence = 1.0;
    d.end_frame = m.num_frames();
  } else {
    d = detect_cycles(m, o.detect);
  }
  const LegLength leg = leg_length(m.skeleton);
  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["frames"] = m.num_frames();
    j["fps"] = m.fps();
    j["period_frames"] = d.period_frames;
    j["confidence"] = d.confidence;
    j["event"] = d.event_definition;
    j["leg_length_mm"] = leg.mean_mm;
    nlohmann::json cycles = nlohmann::json::array();
    for (const GaitCycle& c : d.cycles) cycles.push_back({{"start", c.start}, {"end", c.end}, {"length", c.length()}});
    j["cycles"] = cycles;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << o.file << ": " << d.cycles.size() << " complete cycle(s), period " << d.period_frames << " frames ("
            << d.period_s << " s), confidence " << d.confidence << "\n  " << d.event_definition << "\n";
  for (const GaitCycle& c : d.cycles)
    std::cout << "  [" << c.start << ", " << c.end << ")  " << c.length() << " frames\n";
}

void add_cycles(CLI::App& app) {
  auto o = std::make_shared<CyclesOptions>();
  auto* sub = app.add_subcommand("cycles", "Detect complete gait cycles (walks, runs) as [start, end) frames");
  sub->add_option("file", o->file, "motion file, optionally FILE:START:END")->required();
  sub->add_flag("--json", o->json, "print JSON");
  sub->add_option("--key-frames", o->key_frames, "manual key frames k0,k1,... (cycles [k0,k1), [k1,k2), ...)");
  sub->add_option("--min-period", o->detect.min_period_s, "fastest plausible cycle (s)");
  sub->add_option("--max-period", o->detect.max_period_s, "slowest plausible cycle (s)");
  o->input.add_to(sub);
  sub->callback([o] { run_cycles(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("cycles", 40, add_cycles);
}  // namespace priortrack::cli
