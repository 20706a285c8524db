// bench/bench_kinematics.cpp — forward kinematics and its Jacobian on the CMU subject-07 ASF
// skeleton (body/kinematics.h), per frame of the 07_01 walk:
//
//   BM_Fk<Subset>              positions only (DOF path)
//   BM_FkJacobian<Subset>      positions + 3k x num_dofs Jacobian (DOF path)
//   BM_LayoutFkJacobian<Subset> exp-map pose vector -> decode_with_jacobian -> generalised
//                               FK + 3k x D Jacobian (what the tracker evaluates)
//   BM_ForwardIsometries       the original forward() filling world transforms (baseline)
//
// for Subset = AllJoints (every joint and end site) and Thesis9 (the 9 points of thesis ch.
// 4.3.4.1, body/joint_sets.h thesis9()). Before timing, the DOF Jacobian is checked against
// central differences on frames of the real skeleton (the run aborts above 1e-6 relative error).
// After the run, the FK+J / FK ratios of CPU time per frame are printed (CPU time, not wall
// time, so that a loaded shared machine distorts them less).
//
// Data: $PRIORTRACK_DATA/cmu/07/07.asf and 07_01.amc (default ../shared/data); without them
// every benchmark is skipped with a message.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include "priortrack/body/joint_sets.h"
#include "priortrack/body/kinematics.h"
#include "priortrack/core/data_path.h"
#include "priortrack/io/asf_amc.h"
#include "priortrack/motion/pose_layout.h"

namespace {

using namespace priortrack;

struct Data {
  Motion motion;
  std::unique_ptr<Kinematics> fk;
  std::vector<int> thesis9;
  std::unique_ptr<PoseLayout> layout;
  Eigen::MatrixXd poses;  // reduced exp-map pose vectors of the walk
};

const Data* data() {
  // Built in place: Kinematics and PoseLayout users point into `motion.skeleton`, so the Data
  // must never move after construction.
  static const std::unique_ptr<Data> d = []() -> std::unique_ptr<Data> {
    const auto asf = find_data("cmu/07/07.asf");
    const auto amc = find_data("cmu/07/07_01.amc");
    if (!asf || !amc) return nullptr;
    auto out = std::make_unique<Data>();
    const Skeleton skeleton = read_asf(*asf);
    out->motion = read_amc(*amc, skeleton);
    out->fk = std::make_unique<Kinematics>(out->motion.skeleton);
    for (int j : map_keypoints_to_joints(out->motion.skeleton, thesis9()))
      if (j >= 0) out->thesis9.push_back(j);
    PoseLayoutOptions options;
    options.parameterization = Parameterization::ExpMap;
    out->layout = std::make_unique<PoseLayout>(out->motion.skeleton, options);
    out->layout->fit(out->layout->encode_full(out->motion));
    out->poses = out->layout->encode(out->motion);
    return out;
  }();
  return d.get();
}

std::span<const int> subset(const Data& d, bool thesis9) {
  return thesis9 ? std::span<const int>(d.thesis9) : d.fk->all_joints();
}

// Checks the DOF Jacobian of every joint against central differences on real frames.
bool verify_jacobian(const Data& d) {
  const Kinematics& fk = *d.fk;
  FkWorkspace ws;
  double worst = 0;
  for (int t = 0; t < d.motion.num_frames(); t += d.motion.num_frames() / 8 + 1) {
    const Eigen::VectorXd q = d.motion.frame(t);
    Eigen::MatrixXd J;
    fk.positions_and_jacobian(q, fk.all_joints(), &ws, nullptr, &J);
    Eigen::MatrixXd N(J.rows(), J.cols());
    for (int i = 0; i < fk.num_dofs(); ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(q[i]));
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Matrix3Xd pp = fk.positions(qp), pm = fk.positions(qm);
      N.col(i) = Eigen::Map<const Eigen::VectorXd>(Eigen::Matrix3Xd((pp - pm) / (2 * h)).data(), J.rows());
    }
    worst = std::max(worst, (J - N).cwiseAbs().maxCoeff() / std::max(1.0, N.cwiseAbs().maxCoeff()));
  }
  std::printf("07.asf: %d joints, %d DOFs, thesis9 subset %zu joints; DOF Jacobian vs central differences: max relative error %.2e\n",
              fk.num_joints(), fk.num_dofs(), d.thesis9.size(), worst);
  return worst < 1e-6;
}

void BM_Fk(benchmark::State& state, bool thesis9) {
  const Data* d = data();
  if (!d) return state.SkipWithError("cmu/07/07.asf or 07_01.amc not found under PRIORTRACK_DATA");
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  const auto joints = subset(*d, thesis9);
  int t = 0;
  for (auto _ : state) {
    d->fk->positions(d->motion.frames.row(t).transpose(), joints, &ws, &p);
    benchmark::DoNotOptimize(p.data());
    t = (t + 1) % d->motion.num_frames();
  }
  state.counters["joints"] = static_cast<double>(joints.size());
}

void BM_FkJacobian(benchmark::State& state, bool thesis9) {
  const Data* d = data();
  if (!d) return state.SkipWithError("cmu/07/07.asf or 07_01.amc not found under PRIORTRACK_DATA");
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  Eigen::MatrixXd J;
  const auto joints = subset(*d, thesis9);
  int t = 0;
  for (auto _ : state) {
    d->fk->positions_and_jacobian(d->motion.frames.row(t).transpose(), joints, &ws, &p, &J);
    benchmark::DoNotOptimize(J.data());
    t = (t + 1) % d->motion.num_frames();
  }
  state.counters["joints"] = static_cast<double>(joints.size());
}

void BM_LayoutFkJacobian(benchmark::State& state, bool thesis9) {
  const Data* d = data();
  if (!d) return state.SkipWithError("cmu/07/07.asf or 07_01.amc not found under PRIORTRACK_DATA");
  FkWorkspace ws;
  Eigen::Matrix3Xd p;
  Eigen::MatrixXd J;
  std::vector<JointState> states;
  std::vector<JointGenerator> generators;
  const auto joints = subset(*d, thesis9);
  const Eigen::VectorXd templ = d->motion.frame(0);
  int t = 0;
  Eigen::VectorXd y;
  for (auto _ : state) {
    y = d->poses.row(t).transpose();
    d->layout->decode_with_jacobian(y, templ, &states, &generators);
    d->fk->positions_and_jacobian(states, generators, d->layout->size(), joints, &ws, &p, &J);
    benchmark::DoNotOptimize(J.data());
    t = (t + 1) % d->motion.num_frames();
  }
  state.counters["joints"] = static_cast<double>(joints.size());
  state.counters["pose_dims"] = d->layout->size();
}

void BM_ForwardIsometries(benchmark::State& state) {
  const Data* d = data();
  if (!d) return state.SkipWithError("cmu/07/07.asf or 07_01.amc not found under PRIORTRACK_DATA");
  std::vector<Eigen::Isometry3d> world_T_joint;
  int t = 0;
  for (auto _ : state) {
    d->fk->forward(d->motion.frames.row(t).transpose(), &world_T_joint);
    benchmark::DoNotOptimize(world_T_joint.data());
    t = (t + 1) % d->motion.num_frames();
  }
}

BENCHMARK_CAPTURE(BM_Fk, AllJoints, false);
BENCHMARK_CAPTURE(BM_FkJacobian, AllJoints, false);
BENCHMARK_CAPTURE(BM_LayoutFkJacobian, AllJoints, false);
BENCHMARK_CAPTURE(BM_Fk, Thesis9, true);
BENCHMARK_CAPTURE(BM_FkJacobian, Thesis9, true);
BENCHMARK_CAPTURE(BM_LayoutFkJacobian, Thesis9, true);
BENCHMARK(BM_ForwardIsometries);

// Console output plus the FK+J / FK ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (!r.error_occurred && r.run_type == Run::RT_Iteration) ns_[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    for (const char* subset : {"AllJoints", "Thesis9"}) {
      const auto fk = ns_.find(std::string("BM_Fk/") + subset);
      const auto fkj = ns_.find(std::string("BM_FkJacobian/") + subset);
      const auto lay = ns_.find(std::string("BM_LayoutFkJacobian/") + subset);
      if (fk == ns_.end() || fkj == ns_.end()) continue;
      std::printf("%-9s FK %.0f ns/frame, FK+J %.0f ns/frame, ratio FK+J / FK = %.2f", subset, fk->second, fkj->second,
                  fkj->second / fk->second);
      if (lay != ns_.end()) std::printf("; exp-map layout decode+FK+J %.0f ns/frame (%.2f x FK)", lay->second, lay->second / fk->second);
      std::printf("\n");
    }
  }

 private:
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (const Data* d = data()) {
    if (!verify_jacobian(*d)) {
      std::fprintf(stderr, "bench_kinematics: the analytic Jacobian disagrees with central differences\n");
      return 1;
    }
  } else {
    std::printf("cmu/07/07.asf not found (set PRIORTRACK_DATA): every benchmark is skipped\n");
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
