// bench_pca_tracking — the cost argument of thesis ch. 4.2.2 as a measurement: time per frame
// of the deterministic PCA-motion tracker (pca/pca_tracker.h, Levenberg–Marquardt with
// analytic Jacobians) versus a Condensation particle filter (pca/particle_filter.h) with the
// same model and likelihood, at the particle count needed to reach the same mean 3D error.
//
// Data (bundled CMU, PRIORTRACK_DATA): model learned from 07_01, 07_02, 07_09, 07_10 (M = 33,
// Q(d) >= 0.9), observations of the held-out 07_11 synthesised as `priortrack synth --joints J
// --noise-px 1 --no-global-motion` (thesis ch. 7.2.1). Also measured: the cost of evaluating the
// observation residuals with their Jacobian relative to the residuals alone (ch. 4.2.2: "roughly
// proportional to 1 + log(D) times the cost of computing F_t alone").
//
// Usage: bench_pca_tracking [--joints thesis9|all] [--sigma-e px] [--particles 100,300,...]
//        [--window n] [--json FILE]
// Prints a markdown table; --json writes the figures. Single thread.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pca/pca_costs.h"
#include "priortrack/body/joint_sets.h"
#include "priortrack/core/data_path.h"
#include "priortrack/io/motion_file.h"
#include "priortrack/pca/motion_sources.h"
#include "priortrack/pca/particle_filter.h"
#include "priortrack/pca/pca_tracker.h"
#include "priortrack/track/evaluation.h"
#include "priortrack/track/synth.h"

using namespace priortrack;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  for (std::string p; std::getline(ss, p, ',');) out.push_back(std::stoi(p));
  return out;
}

// Mean seconds of evaluating every observation residual of one frame, without / with Jacobians.
std::pair<double, double> residual_costs(const pca::MotionPca& model, const ObservationSequence& obs) {
  const priortrack::costs::BodyModel body(model.layout(), Eigen::VectorXd::Zero(model.skeleton().num_dofs()), obs.camera, nullptr);
  const SkeletonKeypoints keys = resolve_keypoints(model.skeleton());
  std::vector<int> joints;
  std::vector<Eigen::Vector2d> pixels;
  const auto kp = obs.keypoints();
  for (int k = 0; k < obs.num_joints(); ++k)
    if (kp[static_cast<size_t>(k)] && keys.has(*kp[static_cast<size_t>(k)]) && obs.observed(0, k))
      joints.push_back(keys[*kp[static_cast<size_t>(k)]]), pixels.emplace_back(obs.u(0, k), obs.v(0, k));
  Eigen::Matrix3d Q = Eigen::Matrix3d::Identity();
  priortrack::costs::FrameKinematics fk(body, joints, &Q);
  pca::detail::FramePose pose(model);
  std::vector<std::unique_ptr<pca::detail::PcaJointObservationCost>> costs;
  for (size_t k = 0; k < joints.size(); ++k)
    costs.push_back(std::make_unique<pca::detail::PcaJointObservationCost>(&pose, &fk, static_cast<int>(k), pixels[k], 1.0));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.dims());
  double mu = 0.3, z[3] = {0, 900, 0}, phi[3] = {0, 0, 0};
  const double* params[4] = {x.data(), &mu, z, phi};
  std::vector<double> J0(2 * static_cast<size_t>(model.dims())), J1(2), J2(6), J3(6);
  double* jac[4] = {J0.data(), J1.data(), J2.data(), J3.data()};
  double r[2];
  auto run = [&](bool with_jacobian) {
    const int reps = 2000;
    const auto t0 = Clock::now();
    for (int i = 0; i < reps; ++i) {
      mu += 1e-7;  // defeat the per-frame caches: a new state every time
      for (auto& c : costs) c->Evaluate(params, r, with_jacobian ? jac : nullptr);
    }
    return std::chrono::duration<double>(Clock::now() - t0).count() / reps;
  };
  run(true);
  return {run(false), run(true)};
}

}  // namespace

int main(int argc, char** argv) {
  std::string joints = "thesis9", json_out;
  double sigma_e = 1.0;
  int window = 3;
  std::vector<int> particle_counts = {100, 300, 1000, 3000, 10000};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--joints") joints = v;
    else if (a == "--sigma-e") sigma_e = std::stod(v);
    else if (a == "--particles") particle_counts = parse_list(v);
    else if (a == "--window") window = std::stoi(v);
    else if (a == "--json") json_out = v;
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::vector<std::string> train;
  for (const char* t : {"07_01", "07_02", "07_09", "07_10"}) {
    const auto f = find_data(std::string("cmu/07/") + t + ".amc");
    if (!f) {
      std::cerr << "bench_pca_tracking: bundled CMU data not found (set PRIORTRACK_DATA)\n";
      return 1;
    }
    train.push_back(f->string());
  }
  const pca::MotionPca model = pca::MotionPca::learn(pca::database_from_files(train, {}, {}), {});
  SynthOptions so;
  so.joints = joints;
  so.noise_px = 1.0;
  so.no_global_motion = true;
  Motion truth;
  const ObservationSequence obs = synthesize_observations(load_motion(find_data("cmu/07/07_11.amc")->string()), so, &truth);

  nlohmann::json j;
  j["observations"] = {{"file", "07_11"}, {"joints", joints}, {"frames", obs.num_frames()}, {"noise_px", 1.0}};
  j["model"] = {{"vectors", model.training_info().size()}, {"dims", model.dims()}, {"pose_size", model.pose_size()}};
  pca::PcaTrackerOptions to;
  to.sigma_e = sigma_e;
  to.window = window;
  const pca::PcaTrackResult det = pca::track_pca(model, obs, to);
  const double det_err = evaluate_motion(truth, det.motion).mpjpe_mm;
  j["deterministic"] = {{"mpjpe_mm", det_err}, {"seconds_per_frame", det.seconds_per_frame()}, {"iterations_per_frame", det.mean_iterations()},
                        {"window", window}, {"sigma_e", sigma_e}};
  std::cout << "| tracker | particles | mean 3D error (mm) | ms / frame | likelihood evaluations / frame |\n|---|---|---|---|---|\n";
  std::cout << "| deterministic (LM, window " << window << ") | - | " << det_err << " | " << 1000 * det.seconds_per_frame() << " | "
            << det.mean_iterations() << " iterations |\n";
  nlohmann::json pf_rows = nlohmann::json::array();
  int needed = -1;
  double needed_seconds = 0;
  for (int n : particle_counts) {
    pca::ParticleFilterOptions po;
    po.particles = n;
    po.sigma_e = sigma_e;
    po.init = to;
    const pca::ParticleFilterResult pf = pca::track_particles(model, obs, po);
    const double err = evaluate_motion(truth, pf.motion).mpjpe_mm;
    pf_rows.push_back({{"particles", n}, {"mpjpe_mm", err}, {"seconds_per_frame", pf.seconds_per_frame()}});
    std::cout << "| Condensation | " << n << " | " << err << " | " << 1000 * pf.seconds_per_frame() << " | " << n << " |\n";
    if (needed < 0 && err <= det_err) needed = n, needed_seconds = pf.seconds_per_frame();
  }
  j["particle_filter"] = pf_rows;
  if (needed > 0) {
    j["particles_needed"] = needed;
    j["time_ratio"] = needed_seconds / det.seconds_per_frame();
    std::cout << "\nparticles needed for the deterministic error: " << needed << "; time ratio PF / deterministic = "
              << needed_seconds / det.seconds_per_frame() << "\n";
  } else {
    j["particles_needed"] = nullptr;
    const double last = pf_rows.back()["seconds_per_frame"].get<double>();
    j["time_ratio_at_largest"] = last / det.seconds_per_frame();
    std::cout << "\nno tried particle count reached the deterministic error; at " << particle_counts.back()
              << " particles the PF costs " << last / det.seconds_per_frame() << " x the deterministic time per frame\n";
  }
  const auto [f_only, f_and_j] = residual_costs(model, obs);
  j["residual_cost"] = {{"seconds", f_only}, {"seconds_with_jacobian", f_and_j}, {"ratio", f_and_j / f_only},
                        {"one_plus_log_D", 1 + std::log(static_cast<double>(model.pose_size()))}};
  std::cout << "observation residuals of one frame: " << 1e6 * f_only << " us, with Jacobians " << 1e6 * f_and_j << " us (ratio "
            << f_and_j / f_only << "; 1 + ln D = " << 1 + std::log(static_cast<double>(model.pose_size())) << ")\n";
  if (!json_out.empty()) std::ofstream(json_out) << j.dump(2) << "\n";
  return 0;
}
