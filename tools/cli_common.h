// tools/cli_common.h — small helpers shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "priortrack/core/error.h"
#include "priortrack/io/motion_file.h"

namespace priortrack::cli {

/// Options every command that reads motion files shares: --asf and --bvh-unit-mm.
struct MotionInputOptions {
  std::string asf;
  double bvh_unit_mm = 0.0;

  void add_to(CLI::App* app, const std::string& what = "AMC inputs") {
    app->add_option("--asf", asf, "ASF skeleton for " + what + " (default: NN.asf beside NN_MM.amc, else the only .asf there)");
    app->add_option("--bvh-unit-mm", bvh_unit_mm, "mm per BVH length unit (default: guessed from the body height)")
        ->check(CLI::NonNegativeNumber);
  }
  std::optional<std::filesystem::path> asf_path() const {
    if (asf.empty()) return std::nullopt;
    return std::filesystem::path(asf);
  }
  BvhReadOptions bvh() const {
    BvhReadOptions o;
    o.length_unit_mm = bvh_unit_mm;
    return o;
  }
  Motion load(const std::string& argument) const { return load_motion(argument, asf_path(), bvh()); }
};

/// "X,Y,Z" (three finite numbers) or InvalidArgument "<option>: expected X,Y,Z <what>, found ...".
inline Eigen::Vector3d parse_xyz(const std::string& text, const std::string& option, const std::string& what) {
  double x = 0, y = 0, z = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &z, &tail) != 3 || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(z))
    throw InvalidArgument(option + ": expected X,Y,Z " + what + ", found '" + text + "'");
  return {x, y, z};
}

/// Prints a progress line to stderr (long runs), flushing so it appears at once.
inline void progress(const std::string& line) { std::cerr << line << std::endl; }

}  // namespace priortrack::cli
