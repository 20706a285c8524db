// libFuzzer target: the camera readers must never crash, and only priortrack::Error may escape
// them: parse_camera_json (docs/camera_format.md). A camera that parses must be valid, survive
// the writer and parse again to the same values.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "priortrack/body/camera.h"
#include "priortrack/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  priortrack::PinholeCamera camera;
  try {
    camera = priortrack::parse_camera_json(text, "fuzz_camera.json");
  } catch (const priortrack::Error&) {
    return 0;
  }
  if (!camera.IsValid(nullptr)) std::abort();
  try {
    const priortrack::PinholeCamera back = priortrack::parse_camera_json(priortrack::format_camera_json(camera), "fuzz_written.json");
    if (back.width != camera.width || back.height != camera.height || !(back.fx == camera.fx) ||
        !back.camera_R_world.isApprox(camera.camera_R_world, 1e-12))
      std::abort();
  } catch (const priortrack::Error&) {
    std::abort();
  }
  return 0;
}
