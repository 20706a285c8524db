// tools/cli_common.h — small helpers shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <algorithm>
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

/// "A,B,..." as numbers: every item a whole finite number (no empty item, no trailing text), else nullopt.
inline std::optional<std::vector<double>> parse_number_list(const std::string& text) {
  std::vector<double> values;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      return std::nullopt;
    }
    if (used != item.size() || !std::isfinite(x)) return std::nullopt;
    values.push_back(x);
    start = comma + 1;
  }
  return values;
}

/// Prints a progress line to stderr (long runs), flushing so it appears at once.
inline void progress(const std::string& line) { std::cerr << line << std::endl; }

}  // namespace priortrack::cli
