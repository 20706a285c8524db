// priortrack triangulate --obs CAM1.json --obs CAM2.json [...] --out POINTS.csv [--report R.json]
//   [--inlier-px 25] [--min-views 2] [--no-ransac] — linear multi-view triangulation of the
//   views' keypoints (track/triangulation.h), the `none` reference of multi-view tracking.
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "priortrack/core/atomic_file.h"
#include "priortrack/track/triangulation.h"

namespace priortrack::cli {
namespace {

struct TriangulateOptions {
  std::vector<std::string> obs;
  std::string out, report;
  TriangulationOptions t;
  bool no_ransac = false;
};

void run_triangulate(const TriangulateOptions& o) {
  std::vector<ObservationSequence> views;
  for (const std::string& f : o.obs) views.push_back(read_observations(f));
  TriangulationOptions t = o.t;
  t.ransac = !o.no_ransac;
  const Triangulation tri = triangulate(views, t);
  write_triangulation_csv(o.out, tri);
  if (!o.report.empty()) {
    nlohmann::json j;
    j["views"] = o.obs;
    j["frames"] = tri.num_frames();
    j["keypoints"] = tri.names;
    j["coverage"] = tri.coverage();
    j["view_reprojection_px"] = tri.view_reprojection_px;
    j["view_points"] = tri.view_points;
    j["inlier_px"] = t.inlier_px;
    j["min_views"] = t.min_views;
    j["ransac"] = t.ransac;
    write_file_atomic(o.report, j.dump(2) + "\n");
  }
  std::ostringstream s;
  s << std::setprecision(3) << "triangulated " << tri.names.size() << " keypoints in " << tri.num_frames() << " frames from "
    << views.size() << " views (" << 100 * tri.coverage() << "% of the points); reprojection";
  for (size_t v = 0; v < views.size(); ++v) s << " " << tri.view_reprojection_px[v];
  s << " px; wrote " << o.out;
  progress(s.str());
}

void add_triangulate(CLI::App& app) {
  auto o = std::make_shared<TriangulateOptions>();
  auto* sub = app.add_subcommand("triangulate", "Triangulate the keypoints of several calibrated views (DLT, RANSAC over views)");
  sub->add_option("--obs", o->obs, "observation JSON of one camera (its calibrated camera inside); repeat, at least twice")
      ->required();
  sub->add_option("--out", o->out, "points CSV, as `priortrack fk` writes (mm, empty cells = missing)")->required();
  sub->add_option("--report", o->report, "JSON: coverage, per-view reprojection px");
  sub->add_option("--inlier-px", o->t.inlier_px, "RANSAC inlier threshold, px (default 25)")->check(CLI::PositiveNumber);
  sub->add_option("--min-views", o->t.min_views, "views a point needs (default 2)")->check(CLI::Range(2, 1000));
  sub->add_flag("--no-ransac", o->no_ransac, "one DLT over every observing view");
  sub->callback([o] { run_triangulate(*o); });
}

}  // namespace
PRIORTRACK_COMMAND("triangulate", 68, add_triangulate);
}  // namespace priortrack::cli
