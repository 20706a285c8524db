// libFuzzer target: parse_observations (the 2D observation JSON, docs/observation_format.md)
// must never crash, and only priortrack::Error may escape it -- a bare nlohmann exception (such
// as the number overflow of 1e999) escaping is a finding. Whatever parses must survive the
// writer and parse again to the same shape.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "priortrack/core/error.h"
#include "priortrack/track/observations.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  priortrack::ObservationSequence obs;
  try {
    obs = priortrack::parse_observations(text, "fuzz_obs.json");
  } catch (const priortrack::Error&) {
    return 0;
  }
  try {
    const std::string written = priortrack::format_observations(obs);
    const priortrack::ObservationSequence back = priortrack::parse_observations(written, "fuzz_obs_written.json");
    if (back.num_frames() != obs.num_frames() || back.num_joints() != obs.num_joints()) std::abort();
  } catch (const priortrack::Error&) {
    std::abort();  // accepted observations must be writable and readable again
  }
  return 0;
}
