#include "priortrack/io/skeleton_json.h"

#include <limits>
#include <nlohmann/json.hpp>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {
using nlohmann::json;

json limit_value(double v) {
  if (std::isinf(v)) return v > 0 ? json("inf") : json("-inf");
  return v;
}
double limit_from(const json& j) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    throw InvalidArgument("bad limit '" + s + "'");
  }
  return j.get<double>();
}
const char* source_name(SkeletonSource s) { return s == SkeletonSource::Asf ? "asf" : s == SkeletonSource::Bvh ? "bvh" : "unknown"; }
}  // namespace

std::string skeleton_to_json(const Skeleton& s) {
  json j;
  j["format"] = "priortrack-skeleton";
  j["version"] = 1;
  j["name"] = s.name;
  j["source"] = source_name(s.source);
  j["source_length_unit_mm"] = s.source_length_unit_mm;
  j["source_angles_in_degrees"] = s.source_angles_in_degrees;
  json joints = json::array();
  for (const Joint& jt : s.joints()) {
    json o;
    o["name"] = jt.name;
    o["parent"] = jt.parent;
    o["offset"] = {jt.offset.x(), jt.offset.y(), jt.offset.z()};
    json frame = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) frame.push_back(jt.dof_frame(r, c));
    o["dof_frame"] = frame;
    json ch = json::array(), lim = json::array();
    for (size_t c = 0; c < jt.channels.size(); ++c) {
      ch.push_back(std::string(channel_name(jt.channels[c])));
      lim.push_back({limit_value(jt.limits[c].lower), limit_value(jt.limits[c].upper)});
    }
    o["channels"] = ch;
    o["limits"] = lim;
    o["composition"] = jt.composition;
    o["end_site"] = jt.is_end_site;
    joints.push_back(std::move(o));
  }
  j["joints"] = std::move(joints);
  return j.dump();
}

Skeleton skeleton_from_json(std::string_view text, const std::string& source) {
  try {
    const json j = json::parse(text.begin(), text.end());
    if (j.value("format", std::string()) != "priortrack-skeleton")
      throw ParseError(source, 0, "a priortrack-skeleton JSON document", priortrack::quoted(j.value("format", std::string())));
    Skeleton s;
    s.name = j.at("name").get<std::string>();
    const std::string src = j.value("source", std::string("unknown"));
    s.source = src == "asf" ? SkeletonSource::Asf : src == "bvh" ? SkeletonSource::Bvh : SkeletonSource::Unknown;
    s.source_length_unit_mm = j.value("source_length_unit_mm", 1.0);
    s.source_angles_in_degrees = j.value("source_angles_in_degrees", true);
    for (const auto& o : j.at("joints")) {
      Joint jt;
      jt.name = o.at("name").get<std::string>();
      jt.parent = o.at("parent").get<int>();
      const auto& off = o.at("offset");
      jt.offset = Eigen::Vector3d(off.at(0).get<double>(), off.at(1).get<double>(), off.at(2).get<double>());
      const auto& fr = o.at("dof_frame");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) jt.dof_frame(r, c) = fr.at(static_cast<size_t>(3 * r + c)).get<double>();
      for (const auto& c : o.at("channels")) {
        Channel ch;
        if (!parse_channel(c.get<std::string>(), &ch))
          throw ParseError(source, 0, "a channel name", priortrack::quoted(c.get<std::string>()));
        jt.channels.push_back(ch);
      }
      for (const auto& l : o.at("limits")) jt.limits.push_back({limit_from(l.at(0)), limit_from(l.at(1))});
      jt.composition = o.at("composition").get<std::vector<int>>();
      jt.is_end_site = o.value("end_site", false);
      s.add_joint(std::move(jt));
    }
    return s;
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    throw ParseError(source, 0, "a valid skeleton JSON document", e.what());
  }
}

}  // namespace priortrack
