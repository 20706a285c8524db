// libFuzzer target: parse_asf and parse_amc must never crash; only priortrack::Error may escape.
// The input is split at the first NUL byte into an ASF part and an AMC part (without a NUL both
// parsers see the whole input); the AMC part is read against the fuzzed skeleton when it parses
// and always against a fixed small skeleton. Accepted inputs must survive the writers.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "priortrack/core/error.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/io/convert.h"

namespace {

constexpr std::string_view kSkeleton = R"(:version 1.10
:name fuzz
:units
  length 0.45
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name thigh
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx ry rz
    limits (-160 20) (-70 70) (-60 70)
  end
  begin
    id 2
    name shin
    direction 0 -1 0
    length 7
    axis 0 0 20 XYZ
    dof rx
  end
  begin
    id 3
    name hip
    direction 1 0 0
    length 2
    axis 0 0 0 XYZ
  end
:hierarchy
  begin
    root thigh hip
    thigh shin
  end
)";

const priortrack::Skeleton& fixed_skeleton() {
  static const priortrack::Skeleton s = priortrack::parse_asf(kSkeleton, "fixed.asf");
  return s;
}

bool moderate(const priortrack::Motion& m) {
  if (m.frames.size() > 0 && m.frames.cwiseAbs().maxCoeff() > 1e12) return false;
  for (const auto& j : m.skeleton.joints())
    if (j.offset.cwiseAbs().maxCoeff() > 1e12) return false;
  return true;
}

// Writer round trip of an accepted motion; a failure here is a bug, not bad input.
void check_writers(const priortrack::Motion& m) {
  if (!moderate(m) || m.skeleton.num_joints() > 2000) return;
  try {
    const priortrack::Skeleton s2 = priortrack::parse_asf(priortrack::format_asf(m.skeleton), "fuzz_written.asf");
    const priortrack::Motion m2 = priortrack::parse_amc(priortrack::format_amc(m), s2, "fuzz_written.amc");
    if (m2.num_frames() != m.num_frames() || m2.skeleton.num_dofs() != m.skeleton.num_dofs()) std::abort();
    (void)priortrack::transfer_to_skeleton(priortrack::to_bvh_form(m, "ZXY"), m.skeleton);
  } catch (const priortrack::Error&) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t nul = input.find('\0');
  const std::string_view asf = nul == std::string_view::npos ? input : input.substr(0, nul);
  const std::string_view amc = nul == std::string_view::npos ? input : input.substr(nul + 1);
  try {
    const priortrack::Skeleton s = priortrack::parse_asf(asf, "fuzz.asf");
    if (s.num_joints() <= 2000) {
      try {
        (void)priortrack::format_asf(s);
      } catch (const priortrack::Error&) {
        std::abort();  // every skeleton read from ASF is ASF-compatible
      }
    }
    check_writers(priortrack::parse_amc(amc, s, "fuzz.amc"));
  } catch (const priortrack::Error&) {
  }
  try {
    check_writers(priortrack::parse_amc(amc, fixed_skeleton(), "fuzz_fixed.amc"));
  } catch (const priortrack::Error&) {
  }
  return 0;
}
