// Silhouettes by background subtraction (video/background_subtraction.h): a square moving over
// a still scene (an image folder), recovered by the given background, the median background,
// MOG2 and KNN; errors name the file.
#include <gtest/gtest.h>

#include <unistd.h>

#include "priortrack/core/error.h"
#include "priortrack/video/background_subtraction.h"
#include "support/test_support.h"

namespace priortrack {
namespace {

namespace fs = std::filesystem;

SilhouetteMask square(int w, int h, int x0, int y0, int size) {
  SilhouetteMask m;
  m.width = w;
  m.height = h;
  m.pixels.assign(static_cast<size_t>(w * h), 0);
  for (int v = y0; v < y0 + size; ++v)
    for (int u = x0; u < x0 + size; ++u) m.pixels[static_cast<size_t>(v * w + u)] = 1;
  return m;
}

TEST(BackgroundSubtraction, MovingSquareEveryMethod) {
  const auto dir = testing::temp_dir("bgsub");
  fs::create_directories(dir / "frames");
  const int W = 80, H = 60, N = 12;
  std::vector<SilhouetteMask> truth;
  for (int f = 0; f < N; ++f) {
    truth.push_back(square(W, H, 4 + 5 * f, 20, 12));
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    write_silhouette_mask(dir / "frames" / name, truth.back());
  }
  write_silhouette_mask(dir / "background.png", square(W, H, 0, 0, 0));
  for (const char* method : {"given", "median", "mog2", "knn"}) {
    video::BackgroundSubtractionOptions o;
    o.method = *video::parse_background_method(method);
    o.background = dir / "background.png";
    const SilhouetteSequence s = video::silhouettes_from_video(dir / "frames", o);
    ASSERT_EQ(s.num_frames(), N) << method;
    long long wrong = 0;
    for (int f = 0; f < N; ++f)
      for (size_t i = 0; i < truth[static_cast<size_t>(f)].pixels.size(); ++i)
        wrong += (s.frames[static_cast<size_t>(f)].pixels[i] != 0) != (truth[static_cast<size_t>(f)].pixels[i] != 0);
    // The image methods are near exact; the learnt subtractors (12 frames of history only) within
    // a quarter of the square's area.
    const bool learnt = std::string(method) == "mog2" || std::string(method) == "knn";
    EXPECT_LT(wrong, learnt ? N * 144 / 4 : N * 144 / 10) << method << ": pixels labelled wrongly";
  }
  EXPECT_FALSE(video::parse_background_method("flowers"));
  video::BackgroundSubtractionOptions bad;
  bad.method = video::BackgroundMethod::Given;
  bad.background = dir / "missing.png";
  try {
    video::silhouettes_from_video(dir / "frames", bad);
    ADD_FAILURE() << "missing background accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
  write_silhouette_mask(dir / "small.png", square(40, 30, 0, 0, 0));
  bad.background = dir / "small.png";
  EXPECT_THROW(video::silhouettes_from_video(dir / "frames", bad), InvalidArgument);
}

TEST(BackgroundSubtraction, DecodedFramesGiveTheVideosMasks) {
  // silhouettes_from_frames (track-video's frames, already decoded) is silhouettes_from_video
  // on the same pixels, for every method; a Given background may be passed as an image.
  const auto dir = testing::temp_dir("bgsub_frames");
  fs::create_directories(dir / "frames");
  const int W = 64, H = 48, N = 10;
  std::vector<video::Image> images;
  for (int f = 0; f < N; ++f) {
    const SilhouetteMask m = square(W, H, 3 + 5 * f, 16, 10);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    write_silhouette_mask(dir / "frames" / name, m);
    video::Image im;
    im.width = W;
    im.height = H;
    for (std::uint8_t p : m.pixels) im.bgr.insert(im.bgr.end(), 3, p ? 255 : 0);
    images.push_back(std::move(im));
  }
  write_silhouette_mask(dir / "background.png", square(W, H, 0, 0, 0));
  video::Image black;
  black.width = W;
  black.height = H;
  black.bgr.assign(static_cast<size_t>(W * H * 3), 0);
  for (const char* method : {"given", "median", "mog2", "knn"}) {
    video::BackgroundSubtractionOptions o;
    o.method = *video::parse_background_method(method);
    o.background = dir / "background.png";
    const SilhouetteSequence a = video::silhouettes_from_video(dir / "frames", o);
    const SilhouetteSequence b = video::silhouettes_from_frames(images, "frames in memory", o);
    ASSERT_EQ(a.num_frames(), b.num_frames()) << method;
    for (int f = 0; f < N; ++f)
      EXPECT_EQ(a.frames[static_cast<size_t>(f)].pixels, b.frames[static_cast<size_t>(f)].pixels) << method << ", frame " << f;
    if (o.method == video::BackgroundMethod::Given) {
      o.background = dir / "not_read.png";  // the image given in memory is used instead
      const SilhouetteSequence c = video::silhouettes_from_frames(images, "frames in memory", o, &black);
      for (int f = 0; f < N; ++f) EXPECT_EQ(a.frames[static_cast<size_t>(f)].pixels, c.frames[static_cast<size_t>(f)].pixels) << f;
    }
  }
  EXPECT_THROW(video::silhouettes_from_frames({}, "none", {}), InvalidArgument);
  images[3].width = W / 2;
  images[3].bgr.resize(static_cast<size_t>(W / 2 * H * 3));
  try {
    video::silhouettes_from_frames(images, "odd frames", {});
    ADD_FAILURE() << "frames of different sizes accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("odd frames"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace priortrack
