#include "sim/plots.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <functional>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace dynzone::sim {
namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
}

/// Runs `gnuplot script` in `dir`, its output appended to dir/gnuplot.log. Returns "" or why it failed.
std::string run_gnuplot(const std::string& dir, const std::string& script) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "gnuplot.log", O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string program = "gnuplot", arg = script;
  char* argv[] = {program.data(), arg.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    return "gnuplot could not be started (" + std::string(std::strerror(rc)) + "); run `cd " + dir + " && gnuplot " + script + "`";
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed on " + dir + "/" + script + " (see " + dir + "/gnuplot.log)";
  return "";
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// Shaded stop periods and way-point lines, shared by every panel of a multiplot.
std::string stop_and_waypoint_marks(const session::SeriesOutline& outline, const session::SessionMetrics& metrics) {
  std::ostringstream s;
  int id = 1;
  for (const session::Interval& i : outline.stop_periods)
    s << "set object " << id++ << " rect from first " << i.begin_s << ", graph 0 to first " << i.end_s
      << ", graph 1 behind fc rgb '#d9d9d9' fs solid 1.0 noborder\n";
  id = 1;
  for (double t : metrics.waypoint_times_s)
    s << "set arrow " << id++ << " from first " << t << ", graph 0 to first " << t << ", graph 1 nohead lc rgb 'black' lw 1.5 front\n";
  return s.str();
}

std::string box_style() { return "set grid ytics\nunset key\nset offsets 0, 0, graph 0.05, 0\n"; }

/// The columns of runs.csv, in order (gnuplot's column(i) is index + 1).
struct Column {
  std::string name;
  std::function<double(const session::RunRecord&)> value;
};

const std::vector<Column>& run_columns() {
  static const std::vector<Column> columns = [] {
    std::vector<Column> c = {
        {"approach", [](const session::RunRecord& r) { return double(r.info.approach); }},
        {"run", [](const session::RunRecord& r) { return double(r.info.run); }},
        {"seed", [](const session::RunRecord& r) { return double(r.info.seed); }},
        {"finished", [](const session::RunRecord& r) { return r.metrics.finished ? 1.0 : 0.0; }},
        {"t_time_s", [](const session::RunRecord& r) { return r.metrics.t_time_s; }},
        {"r_idle_pct", [](const session::RunRecord& r) { return r.metrics.r_idle_pct; }},
        {"c_act_ws_pct", [](const session::RunRecord& r) { return r.metrics.c_act_ws_pct; }},
        {"r_stops", [](const session::RunRecord& r) { return double(r.metrics.r_stops); }},
        {"t_stop_rms_s", [](const session::RunRecord& r) { return r.metrics.t_stop_rms_s; }},
    };
    for (int k = 0; k < robot::kNumCapsules; ++k)
      c.push_back({"r_sz" + std::to_string(k + 1) + "_m", [k](const session::RunRecord& r) { return r.metrics.r_sz_rms_m[k]; }});
    for (int i = 0; i < robot::kNumJoints; ++i)
      c.push_back(
          {"tau_stop_max" + std::to_string(i + 1) + "_Nm", [i](const session::RunRecord& r) { return r.metrics.tau_stop_max_Nm[i]; }});
    c.push_back({"min_distance_m", [](const session::RunRecord& r) { return r.metrics.min_distance_m; }});
    c.push_back({"contacts_while_moving", [](const session::RunRecord& r) { return double(r.metrics.contacts_while_moving); }});
    c.push_back({"tracking_rms_rad", [](const session::RunRecord& r) { return r.metrics.tracking_rms_rad; }});
    c.push_back({"stop_end_initial", [](const session::RunRecord& r) { return r.info.stop_end == "initial" ? 1.0 : 0.0; }});
    c.push_back({"stops_per_min", [](const session::RunRecord& r) { return r.metrics.stops_per_min; }});
    c.push_back({"contacts_fast_human", [](const session::RunRecord& r) { return double(r.metrics.contacts_fast_human); }});
    c.push_back({"t_time_finished_s", [](const session::RunRecord& r) { return r.metrics.finished ? r.metrics.t_time_s : NAN; }});
    return c;
  }();
  return columns;
}

int column_number(const std::string& name) {
  const std::vector<Column>& c = run_columns();
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i].name == name) return static_cast<int>(i) + 1;
  throw std::logic_error("runs.csv has no column " + name);
}

bool defined(const std::vector<session::RunRecord>& runs, const RunGroup& group, int column) {
  for (const session::RunRecord& r : runs)
    if (group.member(r) && std::isfinite(run_columns()[column - 1].value(r))) return true;
  return false;
}

std::vector<RunGroup> approach_groups(const std::vector<int>& approaches) {
  std::vector<RunGroup> g;
  for (int a : approaches) g.push_back({"(" + std::to_string(a) + ")", [a](const session::RunRecord& r) { return r.info.approach == a; }});
  return g;
}

/// One panel of box plots. With one column: a box per group at x = 1..n, the groups as x
/// labels. With several: a cluster per column at x = 1..clusters (`labels`), a box per group in
/// each, the groups in the key. The statistics come from box_stats() and are appended to
/// `data` as data blocks ($box<id>, $out<id>; `id` counts them through a script), to be written
/// before the multiplot. Boxes without a defined value are left out.
std::string box_panel(const std::vector<session::RunRecord>& runs, const std::vector<RunGroup>& groups,
                      const std::vector<std::string>& columns, const std::vector<std::string>& labels, int& id, std::ostringstream& data) {
  const bool clustered = columns.size() > 1;
  const size_t n = groups.size(), clusters = clustered ? columns.size() : n;
  const double width = clustered ? 0.8 / static_cast<double>(n) : 0.5;
  std::ostringstream s, plot;
  s << "set xrange [0.4:" << clusters + 0.6 << "]\nset boxwidth " << (clustered ? 0.9 * width : width) << "\nset xtics (";
  for (size_t g = 0; g < clusters; ++g) s << (g ? ", " : "") << quoted(clustered ? labels[g] : groups[g].label) << " " << g + 1;
  s << ")\n";
  std::vector<bool> titled(n, false);
  int elements = 0;
  for (size_t g = 0; g < columns.size(); ++g) {
    const int col = column_number(columns[g]);
    for (size_t i = 0; i < n; ++i) {
      if (!defined(runs, groups[i], col)) continue;
      std::vector<double> values;
      for (const session::RunRecord& r : runs)
        if (groups[i].member(r)) values.push_back(run_columns()[col - 1].value(r));
      const BoxStats b = box_stats(values);
      const double x = clustered ? static_cast<double>(g + 1) + (static_cast<double>(i) - 0.5 * static_cast<double>(n - 1)) * width
                                 : static_cast<double>(i + 1);
      const int k = id++;
      data << "$box" << k << " << EOD\n"
           << x << " " << b.q1 << " " << b.whisker_low << " " << b.whisker_high << " " << b.q3 << " " << b.median << "\nEOD\n$out" << k
           << " << EOD\n";
      for (double o : b.outliers) data << x << " " << o << "\n";
      data << (b.outliers.empty() ? "NaN NaN\n" : "") << "EOD\n";
      const std::string colour = std::string("lc rgb '") + kColours[i % 7] + "'";
      plot << (elements++ ? ", \\\n     " : "plot ") << "$box" << k << " using 1:2:3:4:5 with candlesticks whiskerbars 0.5 " << colour
           << " fs solid 0.35 border lc rgb 'black' " << (clustered && !titled[i] ? "title " + quoted(groups[i].label) : "notitle")
           << ", \\\n     $box" << k << " using 1:6:6:6:6 with candlesticks lc rgb 'black' lw 1.5 notitle"
           << ", \\\n     $out" << k << " using 1:2 with points pt 7 ps 0.4 " << colour << " notitle";
      titled[i] = true;
    }
  }
  if (elements == 0) return s.str() + "set label 1 'no data' at graph 0.5, 0.5 center\nplot [][0:1] -1 notitle\nunset label 1\n";
  return s.str() + plot.str() + "\n";
}

}  // namespace

BoxStats box_stats(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values)
    if (!std::isnan(x)) v.push_back(x);
  BoxStats b;
  b.n = static_cast<int>(v.size());
  if (v.empty()) return b;
  std::sort(v.begin(), v.end());
  auto quantile = [&](double p) {
    const double pos = p * static_cast<double>(v.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  b.q1 = quantile(0.25);
  b.median = quantile(0.5);
  b.q3 = quantile(0.75);
  const double reach = 1.5 * (b.q3 - b.q1);
  b.whisker_low = b.q1;
  b.whisker_high = b.q3;
  for (double x : v) {
    if (x < b.q1 - reach || x > b.q3 + reach) {
      if (b.outliers.empty() || b.outliers.back() != x) b.outliers.push_back(x);
    } else {
      b.whisker_low = std::min(b.whisker_low, x);
      b.whisker_high = std::max(b.whisker_high, x);
    }
  }
  return b;
}

std::string write_sim_plots(const std::string& dir, const session::SeriesOutline& outline, const session::SessionMetrics& metrics,
                            const robot::Vector7d& tau_max_Nm, double r_ws_m) {
  const std::string marks = stop_and_waypoint_marks(outline, metrics);
  std::ostringstream g;
  g << "# The paper's Fig. 7 from control.csv and cycles.csv (written by dynzone sim).\n"
    << "set terminal pngcairo size 1200,1800 font 'Sans,10'\nset output 'fig7.png'\n"
    << "set datafile separator ','\nset datafile columnheaders\nset grid\nset key outside right top\n"
    << "set xrange [0:" << outline.t_end_s << "]\nset lmargin 10\nset rmargin 14\n"
    << marks << "set multiplot layout 6,1 title 'Grey: safety stops; black lines: way points reached'\n"
    << "set ylabel 'q [rad]'\nset title '(a) joint positions'\n"
    << "plot for [i=1:7] 'control.csv' every 5 using 1:(column(1+i)) with lines lw 1.2 title sprintf('q_%d', i)\n"
    << "set ylabel 'qd [rad/s]'\nset title '(b) joint velocities'\n"
    << "plot for [i=1:7] 'control.csv' every 5 using 1:(column(8+i)) with lines lw 1.2 title sprintf('qd_%d', i)\n"
    << "set ylabel 'tau [Nm]'\nset title '(c) joint torques, joints 1-4 (limits dashed)'\n"
    << "plot for [i=1:4] 'control.csv' every 5 using 1:(column(15+i)) with lines lw 1.2 title sprintf('tau_%d', i), \\\n"
    << "     " << tau_max_Nm[0] << " dt 2 lc rgb 'black' notitle, " << -tau_max_Nm[0] << " dt 2 lc rgb 'black' notitle\n"
    << "set title '(d) joint torques, joints 5-7 (limits dashed)'\n"
    << "plot for [i=5:7] 'control.csv' every 5 using 1:(column(15+i)) with lines lw 1.2 title sprintf('tau_%d', i), \\\n"
    << "     " << tau_max_Nm[4] << " dt 2 lc rgb 'black' notitle, " << -tau_max_Nm[4] << " dt 2 lc rgb 'black' notitle\n"
    << "set ylabel 'r_{SZ} [m]'\nset title '(e) safety zone radii (r_{ws} dotted)'\nset yrange [0:*]\nset offsets 0, 0, graph 0.05, 0\n"
    << "plot for [k=1:4] 'cycles.csv' using 1:(column(6+k)) with lines lw 1.2 title sprintf('r_{SZ,%d}', k), \\\n"
    << "     " << r_ws_m << " dt 3 lc rgb 'black' title 'r_{ws}'\n"
    << "set ylabel 't_s [s]'\nset xlabel 'time [s]'\nset title '(f) stop time'\n"
    << "plot 'cycles.csv' using 1:6 with lines lw 1.2 lc rgb '#1f77b4' title 't_s'\n"
    << "unset multiplot\n";
  write_text(dir + "/fig7.gp", g.str());

  // A tracked (recorded or live) person has a position (the chest's middle on the floor) but no
  // heading: its panel is left out.
  const bool has_heading = outline.has_heading;
  std::ostringstream h;
  h << "# The paper's Fig. 8 (human position, base frame) and the human-robot distance, from control.csv.\n"
    << "set terminal pngcairo size 1200," << (has_heading ? 900 : 650) << " font 'Sans,10'\nset output 'fig8.png'\n"
    << "set datafile separator ','\nset datafile columnheaders\nset grid\nset key outside right top\n"
    << "set xrange [0:" << outline.t_end_s << "]\nset lmargin 10\nset rmargin 14\n"
    << marks << "set multiplot layout " << (has_heading ? 3 : 2) << ",1 title '" << (has_heading ? "Simulated human" : "Tracked human")
    << " (grey: safety stops)'\n"
    << "set ylabel '[m]'\nset title 'human position x_h, y_h ("
    << (has_heading ? "z_h = 0, on the floor" : "middle of the first chest capsule") << ")'\n"
    << "plot 'control.csv' every 5 using 1:34 with lines lw 1.2 title 'x_h', '' every 5 using 1:35 with lines lw 1.2 title 'y_h'\n";
  if (has_heading)
    h << "set ylabel '[rad]'\nset title 'heading theta_h (modulo 2 pi: points, so that the wrap draws no line)'\n"
      << "set yrange [0:2*pi]\nset ytics ('0' 0, 'pi/2' pi/2, 'pi' pi, '3pi/2' 3*pi/2, '2pi' 2*pi)\n"
      << "plot 'control.csv' every 5 using 1:(column(36) - 2*pi*floor(column(36)/(2*pi))) with points pt 7 ps 0.3 title 'theta_h'\n"
      << "set autoscale y\nset ytics autofreq\n";
  h << "set ylabel '[m]'\nset xlabel 'time [s]'\nset y2tics 0, 1, 1\nset y2range [-0.1:3]\nset key inside top center horizontal opaque\n"
    << "set title 'smallest human-robot capsule distance; human in the workspace (right axis)'\n"
    << "plot 'control.csv' every 5 using 1:32 with lines lw 1.2 title 'distance', "
       "'' every 5 using 1:33 axes x1y2 with steps lc rgb '#2ca02c' title 'in workspace'\n"
    << "unset multiplot\n";
  write_text(dir + "/fig8.gp", h.str());

  std::string warning = run_gnuplot(dir, "fig7.gp");
  if (warning.empty()) warning = run_gnuplot(dir, "fig8.gp");
  return warning;
}

std::string runs_csv(const std::vector<session::RunRecord>& runs) {
  std::ostringstream out;
  const std::vector<Column>& columns = run_columns();
  for (size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i].name;
  out << "\n";
  char b[32];
  for (const session::RunRecord& r : runs) {
    for (size_t i = 0; i < columns.size(); ++i) {
      const double v = columns[i].value(r);
      if (std::isnan(v))
        std::snprintf(b, sizeof b, "NaN");
      else
        std::snprintf(b, sizeof b, "%.9g", v);
      out << (i ? "," : "") << b;
    }
    out << "\n";
  }
  return out.str();
}

std::string write_campaign_plots(const std::string& dir, const std::vector<session::RunRecord>& runs, const std::vector<int>& approaches,
                                 const robot::Vector7d& tau_max_Nm) {
  std::vector<int> dynamic_approaches;
  for (int a : approaches)
    if (a != 3) dynamic_approaches.push_back(a);
  const std::vector<RunGroup> all = approach_groups(approaches), dynamic = approach_groups(dynamic_approaches);
  const session::RunRecord* approach3 = nullptr;
  for (const session::RunRecord& r : runs)
    if (r.info.approach == 3) {
      approach3 = &r;
      break;
    }
  const bool panels_ab = !dynamic.empty();
  int id = 0;
  std::ostringstream title;
  title << "Box plots over the simulations";
  if (approach3 && panels_ab) {
    const session::SessionMetrics& m = approach3->metrics;
    char b[200];
    std::snprintf(b, sizeof b, "; Approach 3 (not in a, b) has fixed t_s = %.2f s, r_{SZ} = %.3f / %.3f / %.3f / %.3f m", m.t_stop_rms_s,
                  m.r_sz_rms_m[0], m.r_sz_rms_m[1], m.r_sz_rms_m[2], m.r_sz_rms_m[3]);
    title << b;
  }
  std::ostringstream data, panels;
  panels << "set multiplot layout 2," << (panels_ab ? 3 : 2) << " title " << quoted(title.str()) << "\n";
  if (panels_ab) {
    panels << "set title '(a) RMS stop time'\nset ylabel 't_s [s]'\n"
           << box_panel(runs, dynamic, {"t_stop_rms_s"}, {}, id, data)
           << "set title '(b) RMS safety zone radii'\nset ylabel 'r_{SZ} [m]'\nset key top left\n"
           << box_panel(runs, dynamic, {"r_sz1_m", "r_sz2_m", "r_sz3_m", "r_sz4_m"}, {"r_{SZ,1}", "r_{SZ,2}", "r_{SZ,3}", "r_{SZ,4}"}, id,
                        data)
           << "unset key\n";
  }
  panels << "set title '(c) T-TIME'\nset ylabel 'T-TIME [s]'\nset yrange [0:*]\n"
         << box_panel(runs, all, {"t_time_s"}, {}, id, data) << "set title '(d) R-IDLE'\nset ylabel 'R-IDLE [%]'\nset yrange [0:105]\n"
         << box_panel(runs, all, {"r_idle_pct"}, {}, id, data) << "set title '(e) C-ACT-WS'\nset ylabel 'C-ACT-WS [%]'\n"
         << box_panel(runs, all, {"c_act_ws_pct"}, {}, id, data)
         << "set title '(f) R-STOPS'\nset ylabel 'R-STOPS [no.]'\nset yrange [0:*]\n"
         << box_panel(runs, all, {"r_stops"}, {}, id, data) << "unset multiplot\n";
  write_text(dir + "/fig10.gp",
             "# The paper's Fig. 10 (written by dynzone campaign): box statistics inline, the values in runs.csv.\n"
             "set terminal pngcairo size 1500," +
                 std::to_string(panels_ab ? 1000 : 700) + " font 'Sans,10'\nset output 'fig10.png'\n" + box_style() + data.str() +
                 panels.str());

  std::ostringstream data11, panels11;
  panels11 << "set multiplot layout 1,2 title 'Largest |tau_i| while braking (limits dashed)'\n"
           << "set key outside bottom center horizontal\n"
           << "set ylabel '|tau| [Nm]'\nset title 'joints 1-4'\nset yrange [0:" << 1.1 * tau_max_Nm[0] << "]\n"
           << "set arrow 1 from 0.4, " << tau_max_Nm[0] << " to 4.6, " << tau_max_Nm[0] << " nohead dt 2 lc rgb 'black' front\n"
           << box_panel(runs, all, {"tau_stop_max1_Nm", "tau_stop_max2_Nm", "tau_stop_max3_Nm", "tau_stop_max4_Nm"},
                        {"joint 1", "joint 2", "joint 3", "joint 4"}, id, data11)
           << "unset arrow 1\nset title 'joints 5-7'\nset yrange [0:" << 1.1 * tau_max_Nm[4] << "]\n"
           << "set arrow 2 from 0.4, " << tau_max_Nm[4] << " to 3.6, " << tau_max_Nm[4] << " nohead dt 2 lc rgb 'black' front\n"
           << box_panel(runs, all, {"tau_stop_max5_Nm", "tau_stop_max6_Nm", "tau_stop_max7_Nm"}, {"joint 5", "joint 6", "joint 7"}, id,
                        data11)
           << "unset multiplot\n";
  write_text(dir + "/fig11.gp",
             "# The paper's Fig. 11: the largest |tau_i| while braking, per joint and approach; box statistics inline.\n"
             "set terminal pngcairo size 1400,600 font 'Sans,10'\nset output 'fig11.png'\n" +
                 box_style() + data11.str() + panels11.str());

  std::string warning = run_gnuplot(dir, "fig10.gp");
  if (warning.empty()) warning = run_gnuplot(dir, "fig11.gp");
  return warning;
}

std::string write_encounter_plots(const std::string& dir, const std::vector<session::RunRecord>& runs, const std::vector<RunGroup>& groups,
                                  double v_h_mps) {
  std::ostringstream data, panels;
  int id = 0;
  // (a) the contacts per group: bars, the human within v_h and faster apart, the counts on top.
  data << "$contacts << EOD\n";
  int most = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    int within = 0, fast = 0;
    for (const session::RunRecord& r : runs)
      if (groups[g].member(r)) within += r.metrics.contacts_while_moving, fast += r.metrics.contacts_fast_human;
    most = std::max({most, within, fast});
    data << g + 1 << " " << within << " " << fast << "\n";
  }
  data << "EOD\n";
  panels << "set multiplot layout 2,2 title " << quoted("Encounters: " + std::to_string(runs.size()) + " simulations") << "\n"
         << "set title '(a) contacts while moving'\nset ylabel 'contacts [no.]'\nset yrange [0:" << std::max(1, most) * 1.25 << "]\n"
         << "set xrange [0.4:" << groups.size() + 0.6 << "]\nset xtics (";
  for (size_t g = 0; g < groups.size(); ++g) panels << (g ? ", " : "") << quoted(groups[g].label) << " " << g + 1;
  char fast_title[96];
  std::snprintf(fast_title, sizeof fast_title, "human faster than v_h = %.1f m/s (outside the assumption)", v_h_mps);
  panels << ")\nset key top left\nset boxwidth 0.35\nset style fill solid 0.6 border lc rgb 'black'\n"
         << "plot $contacts using ($1-0.18):2 with boxes lc rgb '" << kColours[1] << "' title 'human within v_h', \\\n"
         << "     $contacts using ($1+0.18):3 with boxes lc rgb '" << kColours[3] << "' title " << quoted(fast_title) << ", \\\n"
         << "     $contacts using ($1-0.18):2:(sprintf('%d', $2)) with labels offset 0, 0.7 notitle, \\\n"
         << "     $contacts using ($1+0.18):3:(sprintf('%d', $3)) with labels offset 0, 0.7 notitle\n"
         << "unset key\nset style fill empty\nset autoscale y\n"
         << "set title '(b) stops per minute'\nset ylabel 'stops / min'\nset yrange [0:*]\n"
         << box_panel(runs, groups, {"stops_per_min"}, {}, id, data)
         << "set title '(c) T-TIME (finished encounters)'\nset ylabel 'T-TIME [s]'\n"
         << box_panel(runs, groups, {"t_time_finished_s"}, {}, id, data)
         << "set title '(d) R-IDLE'\nset ylabel 'R-IDLE [%]'\nset yrange [0:105]\n"
         << box_panel(runs, groups, {"r_idle_pct"}, {}, id, data) << "unset multiplot\n";
  write_text(dir + "/encounters.gp",
             "# Encounter campaign (written by dynzone campaign --encounters): box statistics inline, the values in runs.csv.\n"
             "set terminal pngcairo size 1400,900 font 'Sans,10'\nset output 'encounters.png'\n" +
                 box_style() + data.str() + panels.str());
  return run_gnuplot(dir, "encounters.gp");
}

}  // namespace dynzone::sim
