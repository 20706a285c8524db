// tools/pca_options.h — the PCA motion database and model options of the commands that build a
// database (`learn --model pca-motion`, `recognize --leave-one-out`, `generate --cross-validate`):
// --samples, --variance, --dims, --min-dims and, where the command has no --param of its own, --param. One
// declaration, one set of checks, and the library's defaults (pca::MotionDatabaseOptions,
// pca::MotionPcaOptions).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "priortrack/motion/parameterization.h"
#include "priortrack/pca/motion_database.h"
#include "priortrack/pca/motion_pca.h"

namespace priortrack::cli {

struct PcaModelCliOptions {
  int samples = pca::MotionDatabaseOptions{}.samples;  ///< M
  double variance = pca::MotionPcaOptions{}.variance;  ///< Q(d) target
  int dims = pca::MotionPcaOptions{}.dims;             ///< d; 0 = from the variance
  int min_dims = pca::MotionPcaOptions{}.min_dims;     ///< with dims 0: at least this many
  /// Pose parameterisation; empty: pca::MotionDatabaseOptions' default (joint angles).
  std::string param;

  /// `context` prefixes every help text (e.g. "--leave-one-out: "); `with_param` adds --param.
  void add_to(CLI::App* app, const std::string& context, bool with_param) {
    app->add_option("--samples", samples, context + "poses per motion vector M (default " + std::to_string(samples) + ")")
        ->check(CLI::Range(3, 10000));
    app->add_option("--variance", variance, context + "Q(d) target")->check(CLI::Range(0.0, 1.0));
    app->add_option("--dims", dims, context + "number of eigen-motions d (0 = from --variance)")->check(CLI::NonNegativeNumber);
    app->add_option("--min-dims", min_dims,
                    context + "with --dims 0: at least this many eigen-motions (default " + std::to_string(min_dims) +
                        ", the thesis's walking models; 0 = --variance alone)")
        ->check(CLI::NonNegativeNumber);
    if (with_param)
      app->add_option("--param", param, context + "pose parameterisation: euler (default: joint angles) | expmap | quat | cossin");
  }
  /// The database options; `param` (when not empty) overrides this->param.
  pca::MotionDatabaseOptions database(const std::string& param_override = "") const {
    pca::MotionDatabaseOptions o;
    o.samples = samples;
    const std::string& p = param_override.empty() ? param : param_override;
    if (!p.empty()) o.parameterization = parse_parameterization(p);
    return o;
  }
  pca::MotionPcaOptions model() const {
    pca::MotionPcaOptions o;
    o.variance = variance;
    o.dims = dims;
    o.min_dims = min_dims;
    return o;
  }
};

}  // namespace priortrack::cli
