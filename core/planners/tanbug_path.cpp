#include "core/planners/tanbug_path.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/model/path_sampling.h"

namespace aquapath::core {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
// Contact = within r_S of the centre; points we land on are computed on the circle, exact to
// ~1e-14.
constexpr double kContactTol_m = 1e-6;
// An m-line that only grazes the bubble (a tangent, up to rounding) is free.
constexpr double kBlockTol_m = 1e-7;
// Rounding slack when checking points against the column.
constexpr double kColumnTol_m = 1e-9;
// Boundary-following chords stay within r (1 - cos(pi/16)) ~ 2 % of r of the circle.
constexpr double kMaxArcStep_rad = kPi / 8.0;
// Beyond this a leg needs so many steps that the interval is surely a mistake.
constexpr long long kMaxStepsLimit = 10'000'000;

Point along(const Point& from, const Point& to, double step_m) {
  const double d = distance_m(from, to);
  if (d == 0.0) return from;
  return lerp(from, to, step_m / d);
}

Point on_circle(const Point& c, double r_m, double angle_rad) {
  return {c.x_m + r_m * std::cos(angle_rad), c.z_m + r_m * std::sin(angle_rad)};
}

double angle_of(const Point& c, const Point& p) { return std::atan2(p.z_m - c.z_m, p.x_m - c.x_m); }

/// Angle swept from `from` to `to` turning in direction dir (+1 or -1), in [0, 2 pi).
double swept_rad(double from_rad, double to_rad, double dir) {
  double a = std::fmod(dir * (to_rad - from_rad), kTwoPi);
  if (a < 0.0) a += kTwoPi;
  if (a > kTwoPi - 1e-12) a = 0.0;
  return a;
}

bool finite(const Point& p) { return std::isfinite(p.x_m) && std::isfinite(p.z_m); }

bool in_column(const Point& p, const WaterColumn& col, double tol_m) {
  return p.x_m >= col.x_min_m - tol_m && p.x_m <= col.x_max_m + tol_m && p.z_m >= -tol_m &&
         p.z_m <= col.depth_m + tol_m;
}

Point clamp_to_column(const Point& p, const WaterColumn& col) {
  return {std::clamp(p.x_m, col.x_min_m, col.x_max_m), col.clamp_depth(p.z_m)};
}

}  // namespace

namespace tanbug {

std::optional<std::pair<Point, Point>> tangent_points(const Point& from, const Point& centre, double radius_m) {
  const double d = distance_m(from, centre);
  if (!(d > radius_m) || !(radius_m > 0.0)) return std::nullopt;
  // The touching points see `from` at angle acos(r/d) from the centre (Alg. 5 FIND_TANGENT_POINTS).
  const double base = angle_of(centre, from);
  const double alpha = std::acos(radius_m / d);
  return std::make_pair(on_circle(centre, radius_m, base + alpha), on_circle(centre, radius_m, base - alpha));
}

std::optional<std::pair<Point, Point>> circle_intersections(const Point& c1, double r1_m, const Point& c2,
                                                            double r2_m) {
  const double d = distance_m(c1, c2);
  if (d == 0.0 || d > r1_m + r2_m || d < std::abs(r1_m - r2_m)) return std::nullopt;
  // Law of cosines in the triangle c1, c2, intersection (Alg. 5 CIR2INTERSECTION).
  const double cos_a = std::clamp((d * d + r1_m * r1_m - r2_m * r2_m) / (2.0 * d * r1_m), -1.0, 1.0);
  const double a = std::acos(cos_a);
  const double base = angle_of(c1, c2);
  return std::make_pair(on_circle(c1, r1_m, base + a), on_circle(c1, r1_m, base - a));
}

double distance_to_segment_m(const Point& p, const Point& a, const Point& b) {
  const double dx = b.x_m - a.x_m;
  const double dz = b.z_m - a.z_m;
  const double len2 = dx * dx + dz * dz;
  double t = len2 == 0.0 ? 0.0 : ((p.x_m - a.x_m) * dx + (p.z_m - a.z_m) * dz) / len2;
  t = std::clamp(t, 0.0, 1.0);
  return distance_m(p, {a.x_m + t * dx, a.z_m + t * dz});
}

bool segment_enters_disc(const Point& a, const Point& b, const Point& centre, double radius_m, double tol_m) {
  return distance_to_segment_m(centre, a, b) < radius_m - tol_m;
}

}  // namespace tanbug

std::optional<FieldError> validate(const TanBugParams& p) {
  namespace lim = tanbug_limits;
  for (auto error : {check_field("r_s_m", p.r_s_m, lim::kRs_m), check_field("r_r_m", p.r_r_m, lim::kRr_m),
                     check_field("interval_m", p.interval_m, lim::kInterval_m),
                     check_field("max_steps_per_leg", p.max_steps_per_leg, lim::kMaxStepsPerLeg),
                     check_field("n_sense", p.n_sense, lim::kNSense)}) {
    if (error) return error;
  }
  return std::nullopt;
}

std::optional<std::string> validate_tanbug_params(const TanBugParams& p, const WaterColumn& col) {
  auto bad = [](const char* field, double value, const char* accepted) {
    std::ostringstream s;
    s << "tanbug: " << field << " = " << value << " is invalid; expected " << accepted;
    return s.str();
  };
  if (!(col.depth_m > 0.0) || !std::isfinite(col.depth_m)) return bad("column.depth_m", col.depth_m, "> 0");
  if (!(col.x_max_m > col.x_min_m) || !std::isfinite(col.x_min_m) || !std::isfinite(col.x_max_m)) {
    return bad("column.x_max_m", col.x_max_m, "finite and > column.x_min_m");
  }
  if (auto error = validate(p)) return bad(error->field.c_str(), error->value, error->accepted.c_str());
  if (!finite(p.start) || !in_column(p.start, col, kColumnTol_m)) {
    return "tanbug: start = " + to_string(p.start) + " is invalid; expected a point inside the water column";
  }
  if (!finite(p.end) || !in_column(p.end, col, kColumnTol_m)) {
    return "tanbug: end = " + to_string(p.end) + " is invalid; expected a point inside the water column";
  }
  return std::nullopt;
}

TanBugPlanner::TanBugPlanner(const TanBugParams& params, const WaterColumn& column) : params_(params), column_(column) {
  if (auto error = validate_tanbug_params(params, column)) throw std::invalid_argument(*error);
  interval_m_ = std::min(params.interval_m, params.r_r_m);  // §5.8.2
  // A leg is at most: to the far side of the column and back, once round a bubble, one tangent.
  const double diag_m = std::hypot(column.x_max_m - column.x_min_m, column.depth_m);
  const double leg_m = 2.0 * diag_m + kTwoPi * params.r_s_m + 2.0 * (params.r_s_m + params.r_r_m);
  const double derived = std::ceil(leg_m / interval_m_) + std::ceil(kTwoPi / kMaxArcStep_rad) + 64.0;
  if (params.max_steps_per_leg > 0) {
    max_steps_ = params.max_steps_per_leg;
  } else if (derived > static_cast<double>(kMaxStepsLimit)) {
    std::ostringstream s;
    s << "tanbug: interval_m = " << params.interval_m << " is invalid; a leg would take more than " << kMaxStepsLimit
      << " steps in this column";
    throw std::invalid_argument(s.str());
  } else {
    max_steps_ = static_cast<long long>(derived);
  }
  position_ = clamp_to_column(params.start, column);
}

bool TanBugPlanner::set_next_sensor(std::optional<Point> sensor) {
  if (mode_ == Mode::Done || mode_ == Mode::Failed) return false;
  if (sensor && (!finite(*sensor) || !in_column(*sensor, column_, kColumnTol_m))) return false;
  target_sensor_ = sensor;
  to_end_ = !sensor.has_value();
  mode_ = Mode::Depart;
  return true;
}

TanBugPlanner::Status TanBugPlanner::advance(std::vector<Point>& path_out) {
  if (!start_emitted_) {
    path_out.push_back(position_);  // Alg. 3 line 5: the first waypoint is p_start
    start_emitted_ = true;
  }
  for (long long steps = 0;; ++steps) {
    switch (mode_) {
      case Mode::Idle:
        return Status::NeedSensor;
      case Mode::Done:
        return Status::ReachedEnd;
      case Mode::Failed:
        return Status::Failed;
      default:
        break;
    }
    if (steps > max_steps_) {
      mode_ = Mode::Failed;
      std::ostringstream s;
      s << "tanbug: no contact with the " << (to_end_ ? "end" : "next sensor") << " after " << max_steps_
        << " steps (robot at " << to_string(position_) << ")";
      message_ = s.str();
      return Status::Failed;
    }
    step(path_out);
  }
}

Point TanBugPlanner::aim() const { return to_end_ ? params_.end : *target_sensor_; }

void TanBugPlanner::move_to(const Point& p, std::vector<Point>& out) {
  const Point q = clamp_to_column(p, column_);  // only ever corrects rounding: every move stays inside
  if (q != position_) out.push_back(q);
  position_ = q;
}

bool TanBugPlanner::check_contact(std::vector<Point>& out) {
  if (to_end_) {
    if (distance_m(position_, params_.end) > 1e-9) return false;
    move_to(params_.end, out);  // end exactly on the end point
    mode_ = Mode::Done;
    return true;
  }
  if (distance_m(position_, *target_sensor_) > params_.r_s_m + kContactTol_m) return false;
  // On (or, with overlapping bubbles, inside) the bubble: the sensor tells the robot the next one.
  current_sensor_ = target_sensor_;
  target_sensor_.reset();
  contacts_.push_back(position_);
  mode_ = Mode::Idle;
  return true;
}

void TanBugPlanner::step(std::vector<Point>& out) {
  switch (mode_) {
    case Mode::Depart:
      depart(out);
      return;
    case Mode::Approach:
      approach(out);
      return;
    case Mode::Tangent: {
      if (distance_m(position_, tangent_point_) <= interval_m_ + 1e-12) {
        move_to(tangent_point_, out);  // Alg. 3 line 38: close enough, go to the touching point
        if (!check_contact(out)) mode_ = Mode::Approach;
      } else {
        move_to(along(position_, tangent_point_, interval_m_), out);
      }
      return;
    }
    case Mode::Direct: {
      const Point c = *target_sensor_;
      const double d = distance_m(position_, c);
      if (d - interval_m_ <= params_.r_s_m) {
        move_to(along(c, position_, params_.r_s_m), out);  // stop on the bubble
        if (!check_contact(out)) mode_ = Mode::Approach;
      } else {
        move_to(along(position_, c, interval_m_), out);
      }
      return;
    }
    case Mode::Follow: {
      // Alg. 3 line 69 CIRCLECIRCPTS: small arcs along the current bubble.
      if (follow_remaining_rad_ <= follow_step_rad_ + 1e-12) {
        follow_angle_rad_ += follow_dir_ * follow_remaining_rad_;
        follow_remaining_rad_ = 0.0;
        move_to(on_circle(follow_centre_, params_.r_s_m, follow_angle_rad_), out);
        if (!check_contact(out)) mode_ = Mode::Approach;  // the m-line is free from here
      } else {
        follow_angle_rad_ += follow_dir_ * follow_step_rad_;
        follow_remaining_rad_ -= follow_step_rad_;
        move_to(on_circle(follow_centre_, params_.r_s_m, follow_angle_rad_), out);
        check_contact(out);
      }
      return;
    }
    default:
      return;
  }
}

void TanBugPlanner::depart(std::vector<Point>& out) {
  if (check_contact(out)) return;  // already in contact with the new target (overlapping bubbles)
  mode_ = Mode::Approach;
  if (!current_sensor_) return;
  const Point c = *current_sensor_;
  // Inside the current bubble (overlap) the robot cannot avoid it: straight on.
  if (distance_m(position_, c) < params_.r_s_m - kContactTol_m) return;
  // Alg. 5 IF_MOVE_ALONG_CURVE: is the m-line to the target free of the current bubble?
  if (!tanbug::segment_enters_disc(position_, aim(), c, params_.r_s_m, kBlockTol_m)) return;
  if (start_follow(c, aim())) mode_ = Mode::Follow;
}

bool TanBugPlanner::start_follow(const Point& c, const Point& target) {
  const double r = params_.r_s_m;
  std::vector<double> goals_rad;
  // Alg. 3 MOVE_ALONG_CURVE: points of the bubble from which the m-line just grazes it.
  if (auto t = tanbug::tangent_points(target, c, r)) {
    goals_rad.push_back(angle_of(c, t->first));
    goals_rad.push_back(angle_of(c, t->second));
  }
  // Overlapping bubbles: where the boundary enters the target's bubble, contact is made.
  if (!to_end_) {
    if (auto x = tanbug::circle_intersections(c, r, target, r)) {
      goals_rad.push_back(angle_of(c, x->first));
      goals_rad.push_back(angle_of(c, x->second));
    }
  }
  if (goals_rad.empty()) return false;  // target inside the bubble: straight on

  const double from_rad = angle_of(c, position_);
  const double step_rad = std::min(interval_m_ / r, kMaxArcStep_rad);
  double best_arc = -1.0;
  double best_dir = 1.0;
  for (double dir : {1.0, -1.0}) {
    double arc = kTwoPi;
    for (double g : goals_rad) arc = std::min(arc, swept_rad(from_rad, g, dir));
    // Only a way whose points stay in the column will do (chords between them then do too).
    bool inside = true;
    for (double a = step_rad; a < arc && inside; a += step_rad) {
      inside = in_column(on_circle(c, r, from_rad + dir * a), column_, kColumnTol_m);
    }
    inside = inside && in_column(on_circle(c, r, from_rad + dir * arc), column_, kColumnTol_m);
    if (inside && (best_arc < 0.0 || arc < best_arc)) {
      best_arc = arc;
      best_dir = dir;
    }
  }
  if (best_arc <= 0.0) return false;  // already there, or no way round inside the column
  follow_centre_ = c;
  follow_angle_rad_ = from_rad;
  follow_remaining_rad_ = best_arc;
  follow_step_rad_ = step_rad;
  follow_dir_ = best_dir;
  return true;
}

void TanBugPlanner::approach(std::vector<Point>& out) {
  if (to_end_) {
    if (distance_m(position_, params_.end) <= interval_m_) {
      move_to(params_.end, out);
    } else {
      move_to(along(position_, params_.end, interval_m_), out);
    }
    check_contact(out);
    return;
  }
  const Point c = *target_sensor_;
  if (distance_m(position_, c) > params_.r_s_m + params_.r_r_m) {
    // Alg. 3 line 26, erratum 9: a step along the direction of travel. interval <= r_R, so the
    // step ends outside the bubble.
    move_to(along(position_, c, interval_m_), out);
    check_contact(out);
    return;
  }
  choose_tangent();
}

void TanBugPlanner::choose_tangent() {
  const auto t = tanbug::tangent_points(position_, *target_sensor_, params_.r_s_m);
  if (!t) {
    mode_ = Mode::Direct;
    return;
  }
  // Penalties: leaving the column (2) outweighs cutting the bubble just left (1).
  auto penalty = [this](const Point& p) {
    int score = in_column(p, column_, kColumnTol_m) ? 0 : 2;
    if (current_sensor_ && distance_m(position_, *current_sensor_) >= params_.r_s_m - kContactTol_m &&
        tanbug::segment_enters_disc(position_, p, *current_sensor_, params_.r_s_m, kBlockTol_m)) {
      score += 1;
    }
    return score;
  };
  const Point& a = t->first;
  const Point& b = t->second;
  const int pa = penalty(a);
  const int pb = penalty(b);
  if (pa >= 2 && pb >= 2) {
    mode_ = Mode::Direct;  // neither touching point is in the water: head for the centre
    return;
  }
  bool pick_a;
  if (pa != pb) {
    pick_a = pa < pb;
  } else {
    // §4.3.2: minimise dist(robot, O_i) + dist(O_i, end); the first term is equal for both.
    const double da = distance_m(a, params_.end);
    const double db = distance_m(b, params_.end);
    pick_a = std::abs(da - db) > 1e-9 ? da < db : a.z_m <= b.z_m;  // tie: the shallower one
  }
  tangent_point_ = pick_a ? a : b;
  mode_ = Mode::Tangent;
}

TanBugResult tanbug_path(const std::vector<Point>& sensors, const TanBugParams& params, const WaterColumn& column) {
  TanBugResult result;
  if (auto error = validate_tanbug_params(params, column)) {
    result.message = *error;
    return result;
  }
  std::optional<TanBugPlanner> planner;
  try {
    planner.emplace(params, column);
  } catch (const std::invalid_argument& e) {
    result.message = e.what();
    return result;
  }
  auto fail = [&](const std::string& why) {
    result.message = why;
    result.contacts = planner->contacts();
    result.length_m = polyline_length_m(result.path);
    return result;
  };
  // The robot enters the water knowing the nearest sensor; each sensor reached gives the next.
  for (size_t i = 0; i <= sensors.size(); ++i) {
    std::optional<Point> next;
    if (i < sensors.size()) next = sensors[i];
    if (!planner->set_next_sensor(next)) {
      return fail("tanbug: sensor " + std::to_string(i) + " at " + to_string(sensors[i]) +
                  " is not a finite point inside the water column");
    }
    const auto status = planner->advance(result.path);
    if (status == TanBugPlanner::Status::Failed) return fail(planner->message());
    const auto expected = i < sensors.size() ? TanBugPlanner::Status::NeedSensor : TanBugPlanner::Status::ReachedEnd;
    if (status != expected) return fail("tanbug: planner stopped in an unexpected state");
  }
  result.ok = true;
  result.contacts = planner->contacts();
  result.length_m = polyline_length_m(result.path);
  return result;
}

std::vector<Point> tanbug_sensing_points(const std::vector<Point>& path, int n_sense) {
  return every_nth_point(path, n_sense);
}

std::vector<Point> tanbug_sensing_points(const std::vector<Point>& path, const std::vector<double>& xs) {
  return points_at_x(path, xs);
}

}  // namespace aquapath::core
