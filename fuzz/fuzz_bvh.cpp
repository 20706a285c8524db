// libFuzzer target: parse_bvh must never crash; only priortrack::Error may escape it. Whatever
// parses must also survive the writer and parse again (a writer/reader disagreement aborts).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "priortrack/core/error.h"
#include "priortrack/io/bvh.h"
#include "priortrack/io/convert.h"

namespace {

// Values near the double range may overflow when converted back to degrees; they say nothing
// about the reader, so the write/re-read check skips them.
bool moderate(const priortrack::Motion& m) {
  if (m.frames.size() > 0 && m.frames.cwiseAbs().maxCoeff() > 1e12) return false;
  for (const auto& j : m.skeleton.joints())
    if (j.offset.cwiseAbs().maxCoeff() > 1e12) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  priortrack::Motion m;
  try {
    m = priortrack::parse_bvh(text, "fuzz.bvh");
  } catch (const priortrack::Error&) {
    return 0;
  }
  if (!moderate(m) || m.skeleton.num_joints() > 2000) return 0;
  try {
    const std::string written = priortrack::format_bvh(m, {.length_unit_mm = m.skeleton.source_length_unit_mm});
    const priortrack::Motion back =
        priortrack::parse_bvh(written, "fuzz_written.bvh", {.length_unit_mm = m.skeleton.source_length_unit_mm});
    if (back.num_frames() != m.num_frames() || back.skeleton.num_dofs() != m.skeleton.num_dofs()) std::abort();
    (void)priortrack::to_bvh_form(m, "ZXY");
  } catch (const priortrack::Error& e) {
    // A motion the reader accepted must be writable and readable again.
    (void)e;
    std::abort();
  }
  return 0;
}
