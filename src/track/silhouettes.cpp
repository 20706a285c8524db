#include "priortrack/track/silhouettes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"

namespace priortrack {

long long SilhouetteMask::area() const {
  return static_cast<long long>(std::count_if(pixels.begin(), pixels.end(), [](std::uint8_t p) { return p != 0; }));
}

std::vector<double> silhouette_leg_widths(const SilhouetteSequence& silhouettes, double fraction) {
  if (!(fraction > 0 && fraction <= 1)) throw InvalidArgument("silhouette_leg_widths: fraction must be in (0, 1]");
  std::vector<double> out;
  out.reserve(silhouettes.frames.size());
  for (const SilhouetteMask& m : silhouettes.frames) {
    int v0 = m.height, v1 = -1;
    for (int v = 0; v < m.height; ++v)
      for (int u = 0; u < m.width; ++u)
        if (m.foreground(u, v)) {
          v0 = std::min(v0, v), v1 = std::max(v1, v);
          break;
        }
    if (v1 < 0) {
      out.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const int first = v1 - static_cast<int>(std::floor(fraction * (v1 - v0 + 1))) + 1;
    int u0 = m.width, u1 = -1;
    for (int v = std::max(v0, first); v <= v1; ++v)
      for (int u = 0; u < m.width; ++u)
        if (m.foreground(u, v)) u0 = std::min(u0, u), u1 = std::max(u1, u);
    out.push_back(u1 >= u0 ? static_cast<double>(u1 - u0 + 1) : std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

SilhouetteSequence read_silhouette_folder(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw IoError("silhouettes: '" + folder.string() + "' is not a folder (expected a folder of PNG masks)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (e.is_regular_file() && ext == ".png") files.push_back(e.path());
  }
  if (ec) throw IoError("silhouettes: cannot list '" + folder.string() + "': " + ec.message());
  if (files.empty()) throw IoError("silhouettes: the folder '" + folder.string() + "' holds no PNG mask");
  std::sort(files.begin(), files.end());
  SilhouetteSequence seq;
  seq.source = folder.string();
  seq.frames.reserve(files.size());
  for (const fs::path& f : files) {
    cv::Mat raw = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    if (raw.empty()) throw IoError("silhouettes: cannot decode the mask '" + f.string() + "'");
    cv::Mat grey;
    if (raw.depth() == CV_16U) raw.convertTo(raw, CV_8U, 1.0 / 257.0);
    else if (raw.depth() != CV_8U) raw.convertTo(raw, CV_8U);
    if (raw.channels() == 1) grey = raw;
    else {
      std::vector<cv::Mat> ch;
      cv::split(raw, ch);
      const int colour = std::min(3, raw.channels());  // alpha is not evidence
      grey = ch[0].clone();
      for (int c = 1; c < colour; ++c) cv::max(grey, ch[static_cast<size_t>(c)], grey);
    }
    SilhouetteMask m;
    m.width = grey.cols;
    m.height = grey.rows;
    m.source = f.string();
    m.pixels.resize(static_cast<size_t>(m.width) * static_cast<size_t>(m.height));
    for (int v = 0; v < m.height; ++v) {
      const std::uint8_t* row = grey.ptr<std::uint8_t>(v);
      for (int u = 0; u < m.width; ++u) m.pixels[static_cast<size_t>(v) * static_cast<size_t>(m.width) + static_cast<size_t>(u)] = row[u] > 127 ? 1 : 0;
    }
    if (!seq.frames.empty() && (m.width != seq.frames.front().width || m.height != seq.frames.front().height))
      throw InvalidArgument("silhouettes: the mask '" + f.string() + "' is " + std::to_string(m.width) + "x" +
                            std::to_string(m.height) + ", the first one of '" + folder.string() + "' " +
                            std::to_string(seq.frames.front().width) + "x" + std::to_string(seq.frames.front().height));
    seq.frames.push_back(std::move(m));
  }
  return seq;
}

void write_silhouette_mask(const std::filesystem::path& path, const SilhouetteMask& mask) {
  cv::Mat m(mask.height, mask.width, CV_8UC1);
  for (int v = 0; v < mask.height; ++v)
    for (int u = 0; u < mask.width; ++u) m.at<std::uint8_t>(v, u) = mask.foreground(u, v) ? 255 : 0;
  if (!cv::imwrite(path.string(), m)) throw IoError("silhouettes: cannot write '" + path.string() + "'");
}

void check_silhouettes(const SilhouetteSequence& s, const ObservationSequence& view) {
  const std::string vname = view.source.empty() ? std::string("(in memory)") : "'" + view.source + "'";
  const std::string sname = s.source.empty() ? std::string("(in memory)") : "'" + s.source + "'";
  if (s.frames.empty()) throw InvalidArgument("silhouettes: " + sname + " holds no mask");
  if (s.num_frames() != view.num_frames())
    throw InvalidArgument("silhouettes: " + sname + " has " + std::to_string(s.num_frames()) + " masks, the view " + vname +
                          " " + std::to_string(view.num_frames()) + " frames (one mask per frame expected)");
  for (const SilhouetteMask& m : s.frames) {
    if (m.width != view.camera.width || m.height != view.camera.height)
      throw InvalidArgument("silhouettes: the mask '" + (m.source.empty() ? s.source : m.source) + "' is " +
                            std::to_string(m.width) + "x" + std::to_string(m.height) + ", the camera of " + vname + " " +
                            std::to_string(view.camera.width) + "x" + std::to_string(view.camera.height));
    if (m.pixels.size() != static_cast<size_t>(m.width) * static_cast<size_t>(m.height))
      throw InvalidArgument("silhouettes: a mask of " + sname + " has the wrong pixel count");
  }
  // A frame's empty mask is a person out of view (no evidence that frame); every mask empty is
  // a wrong folder, a wrong background or a threshold that keeps nothing.
  bool any = false;
  for (const SilhouetteMask& m : s.frames) any = any || m.area() > 0;
  if (!any)
    throw InvalidArgument("silhouettes: every mask of " + sname + " is empty (expected the person's foreground in "
                          "at least one frame: a wrong folder, background or threshold?)");
}

}  // namespace priortrack
