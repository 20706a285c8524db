#include "priortrack/track/silhouettes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "priortrack/core/error.h"

namespace priortrack {

long long SilhouetteMask::area() const {
  return static_cast<long long>(std::count_if(pixels.begin(), pixels.end(), [](std::uint8_t p) { return p != 0; }));
}

namespace {

/// The k entries of `weights` (> 0) drawn without replacement with probabilities proportional
/// to their weights: the k largest keys log(u) / w (Efraimidis and Spirakis, 2006).
std::vector<int> weighted_without_replacement(const std::vector<double>& weights, int k, std::mt19937& rng) {
  std::vector<int> out;
  if (k <= 0 || weights.empty()) return out;
  std::uniform_real_distribution<double> uniform(std::numeric_limits<double>::min(), 1.0);
  using Key = std::pair<double, int>;
  std::priority_queue<Key, std::vector<Key>, std::greater<Key>> best;  // the k largest keys, smallest on top
  for (size_t i = 0; i < weights.size(); ++i) {
    const double key = std::log(uniform(rng)) / weights[i];
    if (static_cast<int>(best.size()) < k) {
      best.emplace(key, static_cast<int>(i));
    } else if (key > best.top().first) {
      best.pop();
      best.emplace(key, static_cast<int>(i));
    }
  }
  while (!best.empty()) out.push_back(best.top().second), best.pop();
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

SilhouetteSamples sample_silhouette(const SilhouetteMask& mask, int foreground, int background, unsigned seed,
                                    SilhouetteSampling mode) {
  SilhouetteSamples out;
  int u0 = mask.width, v0 = mask.height, u1 = -1, v1 = -1;
  for (int v = 0; v < mask.height; ++v)
    for (int u = 0; u < mask.width; ++u)
      if (mask.foreground(u, v)) u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  if (u1 < 0) return out;
  std::mt19937 rng(seed);
  const int gu = (u1 - u0 + 1) / 2, gv = (v1 - v0 + 1) / 2;
  const int bu0 = std::max(0, u0 - gu), bu1 = std::min(mask.width - 1, u1 + gu);
  const int bv0 = std::max(0, v0 - gv), bv1 = std::min(mask.height - 1, v1 + gv);
  if (mode == SilhouetteSampling::Uniform) {
    std::vector<Eigen::Vector2d> fg;
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u)
        if (mask.foreground(u, v)) fg.emplace_back(u + 0.5, v + 0.5);
    const size_t nf = std::min(fg.size(), static_cast<size_t>(std::max(0, foreground)));
    for (size_t i = 0; i < nf; ++i) {
      std::uniform_int_distribution<size_t> pick(i, fg.size() - 1);
      std::swap(fg[i], fg[pick(rng)]);
    }
    out.foreground.assign(fg.begin(), fg.begin() + static_cast<long>(nf));
    std::uniform_int_distribution<int> du(bu0, bu1), dv(bv0, bv1);
    for (int tries = 0; tries < 20 * background && static_cast<int>(out.background.size()) < background; ++tries) {
      const int u = du(rng), v = dv(rng);
      if (!mask.foreground(u, v)) out.background.emplace_back(u + 0.5, v + 0.5);
    }
    return out;
  }
  // Thickness: distances to the boundary inside the grown box (one pixel of margin so that the
  // box's edge is not taken for the mask's).
  const int x0 = std::max(0, bu0 - 1), y0 = std::max(0, bv0 - 1);
  const int x1 = std::min(mask.width - 1, bu1 + 1), y1 = std::min(mask.height - 1, bv1 + 1);
  cv::Mat fg(y1 - y0 + 1, x1 - x0 + 1, CV_8U), bg;
  for (int v = y0; v <= y1; ++v)
    for (int u = x0; u <= x1; ++u) fg.at<std::uint8_t>(v - y0, u - x0) = mask.foreground(u, v) ? 255 : 0;
  cv::bitwise_not(fg, bg);
  cv::Mat dist_in, dist_out;
  cv::distanceTransform(fg, dist_in, cv::DIST_L2, cv::DIST_MASK_PRECISE);   // foreground: to the background
  cv::distanceTransform(bg, dist_out, cv::DIST_L2, cv::DIST_MASK_PRECISE);  // background: to the foreground
  std::vector<Eigen::Vector2d> fpix, bpix;
  std::vector<double> fw, bw;
  for (int v = bv0; v <= bv1; ++v)
    for (int u = bu0; u <= bu1; ++u) {
      const bool is_fg = mask.foreground(u, v);
      const double d = (is_fg ? dist_in : dist_out).at<float>(v - y0, u - x0);
      (is_fg ? fpix : bpix).emplace_back(u + 0.5, v + 0.5);
      (is_fg ? fw : bw).push_back(1.0 / std::max(1.0, d));
    }
  for (int i : weighted_without_replacement(fw, foreground, rng)) out.foreground.push_back(fpix[static_cast<size_t>(i)]);
  for (int i : weighted_without_replacement(bw, background, rng)) out.background.push_back(bpix[static_cast<size_t>(i)]);
  return out;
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
