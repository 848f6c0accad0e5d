#pragma once
// Flow-state detection that always terminates (docs/flow-states.md): a run is `flowing`
// when it completes its strain; it is arrested when, over a window of `rest_time` stress
// times (eta0/sigma), the strain gained is below `rest_strain` and the recent rate (mean over
// the last window/20) is below max(`rest_rate_fraction` x the rate at the start,
// rest_strain/window): an apparent
// viscosity above rest_time/rest_strain (5000 by default) at any stress. An arrested run is `shear_jammed` when
// the imposed stress is at least `jam_stress` and most contacts are frictional (a
// frictional network carries the load), else `unyielded`. A run whose strain is visibly
// saturating is arrested sooner: the second half of the window gained at most
// `saturation_ratio` of the first half (checked from 1.5 windows into the run on), and the geometric extrapolation of
// that decay leaves less than rest_strain still to come. A creep that decays geometrically is
// arrested sooner still, whatever the window: over `creep_intervals` successive intervals of
// one length (a ladder from `creep_min_interval` time units doubling up to the window) each
// strain gain is at most `creep_ratio` of the one before, the largest non-affine speed has
// relaxed with it, and the extrapolated strain to come is below rest_strain (docs/flow-states.md).
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace jamflow::simulation {

enum class FlowState { flowing, unyielded, shear_jammed };
std::string to_string(FlowState s);

struct FlowStateCriteria {
  double rest_rate_fraction = 0.01;
  double rest_strain = 0.01;
  double rest_time = 50.0;
  double jam_stress = 10.0;
  double frictional_network_fraction = 0.5;
  double saturation_ratio = 0.5;    ///< 0 disables the saturation test
  double min_rest_time = 50.0;      ///< floor of the window, in time units 6 pi eta0 a^2/F0
  double creep_ratio = 0.5;         ///< largest gain ratio of a decaying creep; 0 disables that test
  int creep_intervals = 5;          ///< successive intervals whose gains must decay (creep_intervals - 1 ratios)
  double creep_min_interval = 1.0;  ///< shortest interval of the creep test, time units
  /// Whether the scene has an attraction: without one there is no yield stress, so an
  /// arrest can only be jamming (docs/flow-states.md).
  bool attraction = true;
};

class FlowStateDetector {
 public:
  FlowStateDetector(FlowStateCriteria criteria, double imposed_stress);

  /// Record the state after a step. `initial_rate` is fixed by the first call. `max_speed`
  /// is the largest non-affine particle speed of the step (0 where unknown: then the creep
  /// test judges by the strain alone).
  void record(double time, double strain, double rate, double max_speed = 0.0);
  /// The arrest verdict, if any, given the current frictional fraction of contacts.
  std::optional<FlowState> arrested(double frictional_fraction) const;
  /// Which arrest test holds now: "window", "saturation", "creep" (the first in that order),
  /// or "" (summary.json `arrest_rule`).
  std::string arrest_rule() const;

  /// Samples (time, strain) kept for the window, the creep ladder's grid points and the
  /// initial rate: checkpointed (format 2; restore() also reads the older format 1).
  std::vector<double> serialise() const;
  void restore(const std::vector<double>& data);

 private:
  FlowStateCriteria c_;
  double stress_;
  double initial_rate_ = 0.0;
  bool have_initial_ = false;
  double last_rate_ = 0.0, last_time_ = 0.0, last_strain_ = 0.0;
  double first_time_ = 0.0;                        ///< time of the first record (start of this run's history)
  double strain_at(double time) const;             ///< interpolated in the kept history
  double recent_rate() const;                      ///< mean |rate| over the last window/20
  bool window_arrest() const;                      ///< the apparent-viscosity test over one window
  bool strain_saturating() const;                  ///< geometric decay over the last 1.5 windows
  double window_ = 50.0;                           ///< rest_time in time units: rest_time eta0/|sigma|
  std::deque<std::pair<double, double>> samples_;  ///< (time, strain), spaced >= window/20, 1.5 windows

  /// One rung of the creep test's ladder: the strain at the grid times first_time + n length
  /// (interpolated between records), and the largest speed seen in each interval.
  struct CreepLevel {
    double length = 0.0;
    double next = 0.0;   ///< the next grid time
    double speed = 0.0;  ///< largest max_speed so far in the current interval
    struct Point {
      double time, strain, speed;  ///< speed: the largest in the interval that ends here
    };
    std::deque<Point> points;  ///< the last creep_intervals + 1 grid points
  };
  std::vector<CreepLevel> levels_;
  void start_levels(double t0, double g0);  ///< the ladder from creep_min_interval up to the window, from (t0, g0)
  void advance_levels(double time, double strain, double max_speed);
  bool creep_decayed(const CreepLevel& l) const;  ///< the decay test on one rung
  bool creep_decaying() const;                    ///< on any rung
};

}  // namespace jamflow::simulation
