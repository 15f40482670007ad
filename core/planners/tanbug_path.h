#pragma once
/// TANBUG_PATH: the robot's local path planner, inspired by the Tangent Bug algorithm (thesis §4.3,
/// Alg. 3 and Appendix Alg. 5).
///
/// The robot knows only the sensor it is heading for; the sensor it reaches tells it the next one
/// (§4.3.3). TanBugPlanner is therefore incremental and event-driven: feed it one sensor, let it
/// plan up to that sensor's bubble, feed the next when the robot gets there. No clock, no threads.
///
/// Behaviour, per leg (one target: a sensor, or the end once no sensor is left):
///  1. Departure (on the bubble of the sensor just reached): if the m-line — the straight segment
///     to the target's centre, or to the end — does not enter that bubble, leave along it
///     (Alg. 5 IF_MOVE_ALONG_CURVE). Otherwise follow the bubble boundary, along the shorter way
///     that stays in the column, to the nearest point from which the m-line is free (the tangent
///     points from the target onto the bubble, Alg. 3 MOVE_ALONG_CURVE) or, for bubbles that
///     overlap, to where the boundary enters the target's bubble. Steps are `interval` of arc,
///     at most pi/8 rad so that chords hug the circle.
///  2. Approach: straight towards the target's centre in steps of `interval` along the direction
///     of travel (erratum 9) until the target bubble is within r_R (Alg. 3 line 25).
///  3. Tangent: then along the tangent to the bubble whose touching point is closer to the end
///     (§4.3.3 step 4; both tangents have the same length), preferring one that stays in the column
///     and does not cut the bubble just left. The robot lands on the touching point: contact.
/// The robot is in contact with a sensor (can talk to it) when within r_S of its centre: on its
/// bubble, or inside it when bubbles overlap or sensors are close together (§5.8.3, §5.8.4).
///
/// r_R is the robot's look-ahead: it sees a bubble once within r_R of its boundary and turns onto
/// the tangent; interval is clamped to r_R (§5.8.2) so that a straight step never enters a bubble
/// it has not yet seen. Every loop is bounded (max_steps_per_leg); exceeding it is a failure, never
/// a hang. Where a bubble cannot be avoided inside the column (the robot already inside it, both
/// tangent points or both boundary ways outside the column) the robot goes straight.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/geometry.h"
#include "core/geometry/interval.h"
#include "core/model/water_column.h"

namespace aquapath::core {

/// Parameters of TANBUG_PATH (Alg. 3 "Require", §5.8).
struct TanBugParams {
  double r_s_m = 5.0;         ///< sensor bubble radius r_S (sensing and acoustic range of a sensor)
  double r_r_m = 5.0;         ///< robot look-ahead radius r_R
  double interval_m = 1.0;    ///< step length along the direction of travel; clamped to r_R (§5.8.2)
  Point start;                ///< p_start, inside the column
  Point end;                  ///< p_end, inside the column
  int max_steps_per_leg = 0;  ///< cap on steps between two contacts; 0: derived from the column
  int n_sense = 9;            ///< the robot senses at every floor(N_path / n_sense)-th path point
};

/// What validate(TanBugParams) accepts, field by field; the scenario key table documents these.
namespace tanbug_limits {
inline constexpr Interval kRs_m = Interval::above(0.0);               ///< r_s_m
inline constexpr Interval kRr_m = Interval::above(0.0);               ///< r_r_m
inline constexpr Interval kInterval_m = Interval::above(0.0);         ///< interval_m
inline constexpr Interval kMaxStepsPerLeg = Interval::at_least(0.0);  ///< max_steps_per_leg
inline constexpr Interval kNSense = Interval::closed(1.0, 100000.0);  ///< n_sense
}  // namespace tanbug_limits

/// The first field of `params` (start and end aside: they need a column) that cannot be used, or
/// nullopt.
std::optional<FieldError> validate(const TanBugParams& params);

/// Why `params` cannot be used in `column` (naming the field and value), or nullopt when they can:
/// the column, validate(params), then start and end inside the column.
std::optional<std::string> validate_tanbug_params(const TanBugParams& params, const WaterColumn& column);

/// The incremental, event-driven TANBUG_PATH planner that runs on board the robot (Alg. 3).
class TanBugPlanner {
 public:
  /// What the planner needs next.
  enum class Status {
    NeedSensor,  ///< in contact with the current sensor (or just started): tell me the next one
    ReachedEnd,  ///< the robot is at p_end
    Failed,      ///< a leg exceeded max_steps_per_leg; see message()
  };

  /// Start at params.start; throws std::invalid_argument when validate_tanbug_params fails.
  TanBugPlanner(const TanBugParams& params, const WaterColumn& column);

  /// Set the next target: a sensor, or std::nullopt to head for the end. False (and ignored) for a
  /// non-finite or out-of-column sensor, or once the planner has reached the end or failed.
  bool set_next_sensor(std::optional<Point> sensor);

  /// Plan as far as current knowledge allows, appending path points (the start on the first call).
  Status advance(std::vector<Point>& path_out);

  /// Current robot position, metres.
  Point position() const { return position_; }
  /// Step length actually used: min(interval, r_R) (§5.8.2).
  double interval_m() const { return interval_m_; }
  /// Step cap per leg in use.
  long long max_steps_per_leg() const { return max_steps_; }
  /// The sensor last contacted, if any.
  std::optional<Point> current_sensor() const { return current_sensor_; }
  /// Robot positions at each sensor contact, in order.
  const std::vector<Point>& contacts() const { return contacts_; }
  /// Why the planner failed (empty otherwise).
  const std::string& message() const { return message_; }

 private:
  enum class Mode { Idle, Depart, Approach, Tangent, Direct, Follow, Done, Failed };

  void step(std::vector<Point>& out);
  void depart(std::vector<Point>& out);
  void approach(std::vector<Point>& out);
  void choose_tangent();
  bool start_follow(const Point& centre, const Point& aim);
  bool check_contact(std::vector<Point>& out);
  void move_to(const Point& p, std::vector<Point>& out);
  Point aim() const;

  TanBugParams params_;
  WaterColumn column_;
  double interval_m_ = 1.0;
  long long max_steps_ = 0;

  Point position_;
  bool start_emitted_ = false;
  Mode mode_ = Mode::Idle;
  std::optional<Point> current_sensor_;
  std::optional<Point> target_sensor_;
  bool to_end_ = false;
  std::vector<Point> contacts_;
  std::string message_;

  Point tangent_point_;
  Point follow_centre_;
  double follow_angle_rad_ = 0.0;
  double follow_remaining_rad_ = 0.0;
  double follow_step_rad_ = 0.0;
  double follow_dir_ = 1.0;
};

/// What the batch TANBUG_PATH returns; ok = false with a message instead of throwing.
struct TanBugResult {
  bool ok = false;              ///< true when `path` runs from start to end
  std::string message;          ///< why not (empty when ok)
  std::vector<Point> path;      ///< robot path points, start first, end last
  std::vector<Point> contacts;  ///< where the robot was in contact with each sensor, in order
  double length_m = 0.0;        ///< length of `path`, metres
};

/// TANBUG_PATH over a whole layout (Alg. 3): feeds `sensors` (ordered along the route) one at a
/// time to a TanBugPlanner, exactly as a robot agent would, then heads for the end.
TanBugResult tanbug_path(const std::vector<Point>& sensors, const TanBugParams& params, const WaterColumn& column);

/// The robot's sensing locations: every floor(N_path / n_sense)-th path point (§5.8.1).
std::vector<Point> tanbug_sensing_points(const std::vector<Point>& path, int n_sense);

/// The robot's sensing locations at given x positions along the path.
std::vector<Point> tanbug_sensing_points(const std::vector<Point>& path, const std::vector<double>& xs);

/// Circle geometry of Alg. 5, exposed for tests.
namespace tanbug {

/// The two points where the tangents from `from` touch the circle (FIND_TANGENT_POINTS); nullopt
/// when `from` is not strictly outside it.
std::optional<std::pair<Point, Point>> tangent_points(const Point& from, const Point& centre, double radius_m);

/// The intersections of two circles (CIR2INTERSECTION); nullopt when apart, nested or concentric.
std::optional<std::pair<Point, Point>> circle_intersections(const Point& c1, double r1_m, const Point& c2, double r2_m);

/// Whether segment a-b comes closer than radius_m - tol_m to `centre` (CIR_LINE_INTERSECTION on a
/// segment, IF_MOVE_ALONG_CURVE).
bool segment_enters_disc(const Point& a, const Point& b, const Point& centre, double radius_m, double tol_m);

/// Distance from `p` to segment a-b, metres.
double distance_to_segment_m(const Point& p, const Point& a, const Point& b);

}  // namespace tanbug

}  // namespace aquapath::core
