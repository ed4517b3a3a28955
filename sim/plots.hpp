#pragma once
// Plots with gnuplot (PNG, pngcairo terminal). Each function writes a gnuplot script next to the
// data it reads, so a user can edit and re-run it (`cd DIR && gnuplot fig7.gp`), then runs
// gnuplot on it. Gnuplot's messages go to DIR/gnuplot.log.
//
//   fig7.png  one simulation, the paper's Fig. 7: joint positions, velocities, torques (joints
//             1-4 and 5-7, limits dashed), zone radii (r_ws dotted) and stop time over time;
//             safety stops shaded, way-point arrivals as vertical black lines.
//   fig8.png  the simulated human's position and heading (the paper's Fig. 8) and the
//             human–robot distance, stops shaded the same way.
//   fig10.png a campaign, the paper's Fig. 10: box plots of the RMS stop time and zone radii
//             (Approach 3 omitted, its fixed values in the title, as in the paper), T-TIME, R-IDLE,
//             C-ACT-WS and R-STOPS per approach.
//   encounters.png an encounter campaign: contacts while moving per (approach, stop end) group,
//             the human within v_h and faster apart; box plots of stops per minute, T-TIME and
//             R-IDLE per group.
//   fig11.png a campaign, the paper's Fig. 11: box plots of the largest |tau_i| while braking per
//             joint and approach, limits dashed.
// Box plots as the paper describes them: the median, the quartiles, whiskers to the most extreme
// values that are not outliers (within 1.5 interquartile ranges of the box), outliers as points.
// The statistics are computed here (box_stats) and written into the scripts, rather than left to
// gnuplot's boxplot style, which spreads repeated outliers sideways across neighbouring boxes.

#include "robot/model.hpp"
#include "session/metrics.hpp"
#include "session/series_files.hpp"

#include <functional>
#include <string>
#include <vector>

namespace dynzone::sim {

/// fig7 and fig8 from DIR/control.csv and DIR/cycles.csv, with the stops, the x range and whether
/// a heading is drawn from `outline` (session/series_files.hpp: of a series in memory, or of one
/// streamed to those files). Returns an empty string, or a warning saying why gnuplot failed (the
/// scripts are written regardless).
std::string write_sim_plots(const std::string& dir, const session::SeriesOutline& outline, const session::SessionMetrics& metrics,
                            const robot::Vector7d& tau_max_Nm, double r_ws_m);

/// Box-plot statistics of the non-NaN values: quartiles by linear interpolation between the order
/// statistics (q_p at position p (n - 1) of the sorted values; R's default, Hyndman–Fan type 7),
/// whiskers at the most extreme values within [q1 - 1.5 IQR, q3 + 1.5 IQR], the values beyond as
/// outliers (each distinct value once, ascending).
struct BoxStats {
  int n = 0;
  double q1 = 0.0, median = 0.0, q3 = 0.0;
  double whisker_low = 0.0, whisker_high = 0.0;
  std::vector<double> outliers;
};
BoxStats box_stats(const std::vector<double>& values);

/// Runs drawn together (one box per group): a label and which runs belong.
struct RunGroup {
  std::string label;
  std::function<bool(const session::RunRecord&)> member;
};

/// runs.csv: one row per run, the columns fig10 and fig11 read (NaN for an undefined value).
std::string runs_csv(const std::vector<session::RunRecord>& runs);

/// fig10 and fig11 from DIR/runs.csv, which must hold runs_csv(runs). Boxes without a defined
/// value (e.g. torques of an approach that never stopped) are left out. Same return convention.
std::string write_campaign_plots(const std::string& dir, const std::vector<session::RunRecord>& runs, const std::vector<int>& approaches,
                                 const robot::Vector7d& tau_max_Nm);

/// encounters.png from the runs of an encounter campaign (runs.csv beside it). Same return convention.
std::string write_encounter_plots(const std::string& dir, const std::vector<session::RunRecord>& runs, const std::vector<RunGroup>& groups,
                                  double v_h_mps);

}  // namespace dynzone::sim
