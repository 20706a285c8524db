#include "priortrack/track/person_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "priortrack/core/error.h"

namespace priortrack {

namespace {

std::vector<double> parse_numbers(const std::string& text, size_t n, const std::string& option, const std::string& form) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(x)) throw std::invalid_argument(item);
      values.push_back(x);
    } catch (const std::exception&) {
      throw InvalidArgument(option + ": expected " + form + " (pixels), found '" + text + "'");
    }
  }
  if (values.size() != n) throw InvalidArgument(option + ": expected " + form + " (pixels), found '" + text + "'");
  return values;
}

double box_diagonal(const Eigen::Vector4d& b) { return std::hypot(b[2] - b[0], b[3] - b[1]); }
Eigen::Vector2d box_centre(const Eigen::Vector4d& b) { return {(b[0] + b[2]) / 2, (b[1] + b[3]) / 2}; }

double iou(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (w <= 0 || h <= 0) return 0.0;
  const double inter = w * h;
  const double uni = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

/// Fraction of box a (x0, y0, x1, y1) that lies inside box b.
double inside_fraction(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  const double area = (a[2] - a[0]) * (a[3] - a[1]);
  return w > 0 && h > 0 && area > 0 ? w * h / area : 0.0;
}

/// Median pixel distance over the points both hold confidently; box-centre distance if none.
double person_distance(const PersonKeypoints& a, const PersonKeypoints& b, double min_confidence) {
  std::vector<double> d;
  if (a.size() == b.size())
    for (int i = 0; i < a.size(); ++i)
      if (a.confidence[i] >= min_confidence && b.confidence[i] >= min_confidence && a.confidence[i] > 0 && b.confidence[i] > 0)
        d.push_back(std::hypot(a.u[i] - b.u[i], a.v[i] - b.v[i]));
  if (d.empty()) return (box_centre(a.box(min_confidence)) - box_centre(b.box(min_confidence))).norm();
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

bool PersonSelection::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!point.allFinite() || !box.allFinite()) return fail("person point / box must be finite");
  if (mode == Mode::Box && (box[2] <= 0 || box[3] <= 0)) return fail("person box width and height must be positive");
  if (!(min_confidence >= 0 && min_confidence <= 1)) return fail("min_confidence must lie in [0, 1]");
  if (min_points < 1) return fail("min_points must be at least 1");
  if (!(max_jump > 0)) return fail("max_jump must be positive");
  return true;
}

PersonSelection parse_person_point(const std::string& text, const std::string& option) {
  const auto v = parse_numbers(text, 2, option, "X,Y");
  PersonSelection s;
  s.mode = PersonSelection::Mode::Point;
  s.point = {v[0], v[1]};
  return s;
}

PersonSelection parse_person_box(const std::string& text, const std::string& option) {
  const auto v = parse_numbers(text, 4, option, "X,Y,W,H");
  if (v[2] <= 0 || v[3] <= 0) throw InvalidArgument(option + ": expected a positive width and height, found '" + text + "'");
  PersonSelection s;
  s.mode = PersonSelection::Mode::Box;
  s.box = {v[0], v[1], v[2], v[3]};
  return s;
}

PersonFollower::PersonFollower(PersonSelection selection, std::string source)
    : selection_(std::move(selection)), source_(std::move(source)) {
  std::string error;
  if (!selection_.IsValid(&error)) throw InvalidArgument("person selection: " + error);
}

int PersonFollower::first(const std::vector<PersonKeypoints>& people) const {
  const double mc = selection_.min_confidence;
  int best = -1;
  double best_value = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < people.size(); ++i) {
    const PersonKeypoints& p = people[i];
    if (p.count(mc) < selection_.min_points) continue;
    const Eigen::Vector4d b = p.box(mc);
    double value = 0;
    switch (selection_.mode) {
      case PersonSelection::Mode::Largest: value = (b[2] - b[0]) * (b[3] - b[1]); break;
      case PersonSelection::Mode::Point: {
        const double gx = 0.05 * (b[2] - b[0]), gy = 0.05 * (b[3] - b[1]);
        const Eigen::Vector2d& q = selection_.point;
        if (q.x() < b[0] - gx || q.x() > b[2] + gx || q.y() < b[1] - gy || q.y() > b[3] + gy) continue;
        value = -(box_centre(b) - q).norm();
        break;
      }
      case PersonSelection::Mode::Box: {
        // "The person in this box": at least half of the person's own box inside it; of
        // several, the best overlap. A larger person who merely reaches into the box is not it.
        const Eigen::Vector4d& s = selection_.box;
        const Eigen::Vector4d given(s[0], s[1], s[0] + s[2], s[1] + s[3]);
        value = iou(b, given);
        if (value <= 0 || inside_fraction(b, given) < 0.5) continue;
        break;
      }
    }
    if (value > best_value) {
      best_value = value;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void PersonFollower::reject_last() {
  if (!can_reject_) return;
  can_reject_ = false;
  others_.push_back(last_);
  last_ = before_last_;
  missing_ = before_missing_ + 1;
  if (last_.size() == 0) started_ = false;  // the first choice refused: choose again
}

int PersonFollower::next(const std::vector<PersonKeypoints>& people) {
  const int frame = frame_++;
  can_reject_ = false;
  const double mc = selection_.min_confidence;
  if (!started_) {
    const bool anyone = std::any_of(people.begin(), people.end(), [&](const PersonKeypoints& p) { return p.count(mc) >= selection_.min_points; });
    const bool must = selection_.require_in_first_frame ? frame == 0 : (anyone && selection_.mode != PersonSelection::Mode::Largest);
    const int i = first(people);
    if (i < 0) {
      if (must || (selection_.require_in_first_frame && frame == 0)) {
        std::ostringstream m;
        m << source_ << ": person not found in the first frame";
        if (selection_.mode == PersonSelection::Mode::Point)
          m << " at pixel (" << selection_.point.x() << ", " << selection_.point.y() << ")";
        else if (selection_.mode == PersonSelection::Mode::Box)
          m << " in box (" << selection_.box[0] << ", " << selection_.box[1] << ", " << selection_.box[2] << ", " << selection_.box[3] << ")";
        m << ": " << people.size() << " people detected";
        throw InvalidArgument(m.str());
      }
      return -1;
    }
    started_ = true;
    before_last_ = PersonKeypoints{};
    before_missing_ = 0;
    can_reject_ = true;
    last_ = people[static_cast<size_t>(i)];
    others_.clear();
    for (size_t j = 0; j < people.size(); ++j)
      if (static_cast<int>(j) != i) others_.push_back(people[j]);
    missing_ = 0;
    return i;
  }
  const double gate = selection_.max_jump * std::max(box_diagonal(last_.box(mc)), 20.0) * (1.0 + 0.5 * missing_);
  int best = -1;
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < people.size(); ++i) {
    const PersonKeypoints& p = people[i];
    if (p.count(mc) < selection_.min_points) continue;
    const double d = person_distance(p, last_, mc);
    if (d >= gate || d >= best_distance) continue;
    // Closer to someone else's last position: that is the other person.
    bool theirs = false;
    for (const PersonKeypoints& o : others_)
      if (person_distance(p, o, mc) < 0.5 * d) theirs = true;
    if (theirs) continue;
    best_distance = d;
    best = static_cast<int>(i);
  }
  others_.clear();
  for (size_t j = 0; j < people.size(); ++j)
    if (static_cast<int>(j) != best) others_.push_back(people[j]);
  if (best < 0) {
    ++missing_;
    return -1;
  }
  before_last_ = last_;
  before_missing_ = missing_;
  can_reject_ = true;
  last_ = people[static_cast<size_t>(best)];
  missing_ = 0;
  return best;
}

std::vector<int> select_person(const std::vector<std::vector<PersonKeypoints>>& frames, const PersonSelection& selection,
                               const std::string& source) {
  PersonFollower follower(selection, source);
  std::vector<int> out;
  out.reserve(frames.size());
  for (const auto& people : frames) out.push_back(follower.next(people));
  return out;
}

}  // namespace priortrack
