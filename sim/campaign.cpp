#include "sim/campaign.hpp"

#include "safety/task_generator.hpp"
#include "sim/plots.hpp"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace dynzone::sim {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes through a temporary file in the same folder and a rename, so that readers (and an
/// interruption) see either the old file or the whole new one.
void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

/// The folder of a job's group under DIR/runs: a<A>, or a<A>_<stop end> for encounters.
std::string group_name(const CampaignPlan& plan, int job) {
  const std::string a = "a" + std::to_string(plan.approach_of(job));
  return plan.is_encounters() ? a + "_" + robot::to_string(plan.stop_end_of(job)) : a;
}

std::string run_path(const std::string& dir, const CampaignPlan& plan, int job) {
  char name[64];
  std::snprintf(name, sizeof name, plan.is_encounters() ? "/scene_%05d.json" : "/run_%05d.json", plan.run_of(job));
  return dir + "/runs/" + group_name(plan, job) + name;
}

// --- plan <-> JSON ------------------------------------------------------------------------------

Json angles_json(const ArmAngles& a) { return Json::array({a.flexion_rad, a.abduction_rad, a.rotation_rad, a.elbow_rad}); }

Json human_json(const HumanParams& h) {
  Json body;
  body["stature_m"] = h.body.stature_m;
  body["shoulder_height_m"] = h.body.shoulder_height_m;
  body["chin_height_m"] = h.body.chin_height_m;
  body["shoulder_spacing_m"] = h.body.shoulder_spacing_m;
  body["chest_radius_m"] = h.body.chest_radius_m;
  body["head_radius_m"] = h.body.head_radius_m;
  body["upper_arm_length_m"] = h.body.upper_arm_length_m;
  body["upper_arm_radius_m"] = h.body.upper_arm_radius_m;
  body["forearm_length_m"] = h.body.forearm_length_m;
  body["forearm_radius_m"] = h.body.forearm_radius_m;
  Json arms;
  arms["posture_rad"] = angles_json(h.arms.posture);
  arms["swing_amplitude_rad"] = angles_json(h.arms.swing_amplitude);
  arms["swing_period_s"] = h.arms.swing_period_s;
  Json path;
  path["length_m"] = h.path.length_m;
  path["width_m"] = h.path.width_m;
  path["lap_time_s"] = h.path.lap_time_s;
  path["v_peak_mps"] = h.path.v_peak_mps;
  path["centre_Base_m"] = Json::array({h.path.centre_Base_m.x(), h.path.centre_Base_m.y()});
  path["yaw_rad"] = h.path.yaw_rad;
  path["start_time_s"] = h.path.start_time_s;
  Json j;
  j["body"] = body;
  j["arms"] = arms;
  j["path"] = path;
  return j;
}

/// Strict reader: every key must be present; `field` tracks the key for error messages.
struct Reader {
  const std::string& where;
  std::string field;
  const Json& at(const Json& j, const char* key, const std::string& prefix = "") {
    field = prefix + key;
    if (!j.is_object() || !j.contains(key)) throw std::runtime_error(where + ": missing field '" + field + "'");
    return j.at(key);
  }
  double num(const Json& j, const char* key, const std::string& prefix = "") { return at(j, key, prefix).get<double>(); }
  ArmAngles angles(const Json& j, const char* key, const std::string& prefix) {
    const Json& a = at(j, key, prefix);
    if (!a.is_array() || a.size() != 4) throw std::runtime_error(where + ": '" + field + "' needs 4 angles");
    return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>(), a[3].get<double>()};
  }
};

HumanParams human_from_json(const Json& j, Reader& r) {
  HumanParams h;
  const Json& body = r.at(j, "body", "human.");
  const std::string b = "human.body.";
  h.body.stature_m = r.num(body, "stature_m", b);
  h.body.shoulder_height_m = r.num(body, "shoulder_height_m", b);
  h.body.chin_height_m = r.num(body, "chin_height_m", b);
  h.body.shoulder_spacing_m = r.num(body, "shoulder_spacing_m", b);
  h.body.chest_radius_m = r.num(body, "chest_radius_m", b);
  h.body.head_radius_m = r.num(body, "head_radius_m", b);
  h.body.upper_arm_length_m = r.num(body, "upper_arm_length_m", b);
  h.body.upper_arm_radius_m = r.num(body, "upper_arm_radius_m", b);
  h.body.forearm_length_m = r.num(body, "forearm_length_m", b);
  h.body.forearm_radius_m = r.num(body, "forearm_radius_m", b);
  const Json& arms = r.at(j, "arms", "human.");
  const std::string a = "human.arms.";
  h.arms.posture = r.angles(arms, "posture_rad", a);
  h.arms.swing_amplitude = r.angles(arms, "swing_amplitude_rad", a);
  h.arms.swing_period_s = r.num(arms, "swing_period_s", a);
  const Json& path = r.at(j, "path", "human.");
  const std::string p = "human.path.";
  h.path.length_m = r.num(path, "length_m", p);
  h.path.width_m = r.num(path, "width_m", p);
  h.path.lap_time_s = r.num(path, "lap_time_s", p);
  h.path.v_peak_mps = r.num(path, "v_peak_mps", p);
  const Json& c = r.at(path, "centre_Base_m", p);
  if (!c.is_array() || c.size() != 2) throw std::runtime_error(r.where + ": '" + r.field + "' needs 2 numbers");
  h.path.centre_Base_m = {c[0].get<double>(), c[1].get<double>()};
  h.path.yaw_rad = r.num(path, "yaw_rad", p);
  h.path.start_time_s = r.num(path, "start_time_s", p);
  return h;
}

// --- statistics and the summary -------------------------------------------------------------------

struct Stat {
  double mean = kNaN, std = kNaN, min = kNaN, max = kNaN;
  int n = 0;
};

/// Mean, sample standard deviation (n - 1; 0 for one value), min and max of the non-NaN values,
/// summed in the given order.
Stat stat_of(const std::vector<double>& values) {
  Stat s;
  double sum = 0.0;
  for (double v : values) {
    if (std::isnan(v)) continue;
    sum += v;
    s.min = s.n == 0 ? v : std::min(s.min, v);
    s.max = s.n == 0 ? v : std::max(s.max, v);
    ++s.n;
  }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  double sq = 0.0;
  for (double v : values)
    if (!std::isnan(v)) sq += (v - s.mean) * (v - s.mean);
  s.std = s.n > 1 ? std::sqrt(sq / (s.n - 1)) : 0.0;
  return s;
}

Json number(double v) { return std::isnan(v) ? Json(nullptr) : Json(v); }

Json stat_json(const Stat& s) {
  Json j;
  j["mean"] = number(s.mean);
  j["std"] = number(s.std);
  j["min"] = number(s.min);
  j["max"] = number(s.max);
  j["n"] = s.n;
  return j;
}

template <typename F>
Stat stat_over(const std::vector<const session::RunRecord*>& runs, F value) {
  std::vector<double> v;
  v.reserve(runs.size());
  for (const session::RunRecord* r : runs) v.push_back(value(r->metrics));
  return stat_of(v);
}

std::vector<const session::RunRecord*> runs_of(const std::vector<session::RunRecord>& runs, int approach) {
  std::vector<const session::RunRecord*> out;
  for (const session::RunRecord& r : runs)
    if (r.info.approach == approach) out.push_back(&r);
  return out;
}

std::string fmt(double v, int decimals) {
  if (std::isnan(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string cell(const Stat& s, int decimals) {
  if (s.n == 0) return "–";
  return fmt(s.mean, decimals) + " ± " + fmt(s.std, decimals) + " (" + fmt(s.min, decimals) + ", " + fmt(s.max, decimals) + ")";
}

// --- the encounter summary ------------------------------------------------------------------------

struct Group {
  int approach = 1;
  robot::StopEnd stop_end = robot::StopEnd::kMinimumJerk;
  std::string label() const { return "(" + std::to_string(approach) + ") " + robot::to_string(stop_end); }
};

std::vector<Group> groups_of(const CampaignPlan& plan) {
  std::vector<Group> g;
  for (int a : plan.approaches)
    for (robot::StopEnd e : plan.stop_ends) g.push_back({a, e});
  return g;
}

std::vector<const session::RunRecord*> runs_of(const std::vector<session::RunRecord>& runs, const Group& g) {
  std::vector<const session::RunRecord*> out;
  for (const session::RunRecord& r : runs)
    if (r.info.approach == g.approach && r.info.stop_end == robot::to_string(g.stop_end)) out.push_back(&r);
  return out;
}

std::vector<const session::RunRecord*> finished(const std::vector<const session::RunRecord*>& rs) {
  std::vector<const session::RunRecord*> out;
  for (const session::RunRecord* r : rs)
    if (r->metrics.finished) out.push_back(r);
  return out;
}

/// Totals of one group's encounters.
struct EncounterCounts {
  int unfinished = 0, fast = 0, contacts = 0, contacts_fast = 0, contacts_idle = 0, with_contact = 0;
  int stops_person = 0, stops_input = 0, stops_deadline = 0;
  double late_max_ms = 0.0;
};

EncounterCounts counts_of(const std::vector<const session::RunRecord*>& rs, double v_h) {
  EncounterCounts c;
  for (const session::RunRecord* r : rs) {
    const session::SessionMetrics& m = r->metrics;
    c.unfinished += !m.finished;
    c.fast += m.human_fastest_mps > v_h;
    c.contacts += m.contacts_while_moving;
    c.contacts_fast += m.contacts_fast_human;
    c.contacts_idle += m.contacts_above_idle_speed;
    c.with_contact += m.contacts_while_moving > 0;
    c.stops_person += m.stops_for_person;
    c.stops_input += m.stops_for_input;
    c.stops_deadline += m.stops_for_deadline;
    c.late_max_ms = std::max(c.late_max_ms, m.late_max_ms);
  }
  return c;
}

std::string encounter_summary_json(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs) {
  Json j;
  j["plan"] = Json::parse(plan.to_json());
  j["runs_expected"] = plan.num_jobs();
  j["runs_present"] = runs.size();
  j["complete"] = static_cast<int>(runs.size()) == plan.num_jobs();
  const EncounterCounts all = counts_of(
      [&] {
        std::vector<const session::RunRecord*> v;
        for (const session::RunRecord& r : runs) v.push_back(&r);
        return v;
      }(),
      plan.encounter.v_human_mps);
  j["contacts_while_moving"] = all.contacts;
  j["contacts_fast_human"] = all.contacts_fast;
  Json per = Json::array();
  for (const Group& g : groups_of(plan)) {
    const std::vector<const session::RunRecord*> rs = runs_of(runs, g);
    const EncounterCounts c = counts_of(rs, plan.encounter.v_human_mps);
    Json s;
    s["approach"] = g.approach;
    s["stop_end"] = robot::to_string(g.stop_end);
    s["encounters"] = rs.size();
    s["unfinished"] = c.unfinished;
    s["fast_human_encounters"] = c.fast;
    s["contacts_while_moving"] = c.contacts;
    s["contacts_fast_human"] = c.contacts_fast;
    s["contacts_above_idle_speed"] = c.contacts_idle;
    s["encounters_with_contact"] = c.with_contact;
    s["stops_per_min"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.stops_per_min; }));
    s["r_stops"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return static_cast<double>(m.r_stops); }));
    s["stops_for_person"] = c.stops_person;
    s["stops_for_input"] = c.stops_input;
    s["stops_for_deadline"] = c.stops_deadline;
    s["t_time_s"] = stat_json(stat_over(finished(rs), [](const session::SessionMetrics& m) { return m.t_time_s; }));
    s["r_idle_pct"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.r_idle_pct; }));
    s["c_act_ws_pct"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.c_act_ws_pct; }));
    s["min_distance_m"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.min_distance_m; }));
    s["late_max_ms"] = c.late_max_ms;
    per.push_back(s);
  }
  j["groups"] = per;
  return j.dump(2) + "\n";
}

std::string encounter_summary_markdown(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs) {
  std::ostringstream md;
  md << "# Encounter campaign summary\n\n"
     << plan.num_jobs() << " encounters (scenes of seeds " << plan.seed << "–" << plan.task_seed(plan.run_of(plan.num_jobs() - 1))
     << ", each run by " << plan.num_groups() << " groups of approach and stop end), solver `" << safety::to_string(plan.solver) << "`; "
     << runs.size() << " present" << (static_cast<int>(runs.size()) == plan.num_jobs() ? "" : " (INCOMPLETE)")
     << ".\nContacts are counted against the true person; those within 1 s of the true person moving faster than v_h = "
     << fmt(plan.encounter.v_human_mps, 2)
     << " m/s are outside the zones' assumption and counted apart. Values: mean ± standard "
        "deviation (minimum, maximum); T-TIME over the finished encounters.\n\n"
     << "| Group | encounters | contacts while moving | contacts, human faster than v_h | unfinished | stops / min | "
        "T-TIME [s] | R-IDLE [%] | stops: person / input / deadline | min. distance [m] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Group& g : groups_of(plan)) {
    const std::vector<const session::RunRecord*> rs = runs_of(runs, g);
    const EncounterCounts c = counts_of(rs, plan.encounter.v_human_mps);
    md << "| " << g.label() << " | " << rs.size() << " | " << c.contacts << " | " << c.contacts_fast << " (in " << c.fast
       << " fast scenes) | " << c.unfinished << " | "
       << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.stops_per_min; }), 1) << " | "
       << cell(stat_over(finished(rs), [](const session::SessionMetrics& m) { return m.t_time_s; }), 2) << " | "
       << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.r_idle_pct; }), 1) << " | " << c.stops_person << " / "
       << c.stops_input << " / " << c.stops_deadline << " | "
       << fmt(stat_over(rs, [](const session::SessionMetrics& m) { return m.min_distance_m; }).min, 3) << " |\n";
  }
  return md.str();
}

// --- worker processes ----------------------------------------------------------------------------

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_interrupt(int) { g_interrupted = 1; }

/// Installs the interrupt handlers (SIGINT, SIGTERM) and ignores SIGPIPE for its lifetime.
class SignalGuard {
 public:
  SignalGuard() {
    g_interrupted = 0;
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, &old_pipe_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGPIPE, &old_pipe_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{}, old_pipe_{};
};

bool write_all(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

struct Worker {
  pid_t pid = -1;
  int to_fd = -1;    // its stdin
  int from_fd = -1;  // its stdout
  int job = -1;      // the job it is running, -1 when idle
  std::string buffer;
  bool alive = false;
};

Worker spawn_worker(const std::vector<std::string>& argv_strings) {
  int to[2], from[2];
  if (::pipe2(to, O_CLOEXEC) != 0 || ::pipe2(from, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, to[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, from[1], STDOUT_FILENO);
  std::vector<char*> argv;
  for (const std::string& a : argv_strings) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Worker w;
  const int rc = posix_spawn(&w.pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(to[0]);
  ::close(from[1]);
  if (rc != 0) {
    ::close(to[1]);
    ::close(from[0]);
    throw std::runtime_error("cannot start the worker '" + argv_strings[0] + "': " + std::strerror(rc));
  }
  w.to_fd = to[1];
  w.from_fd = from[0];
  w.alive = true;
  return w;
}

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(seconds, 0.0));
  char b[32];
  if (s >= 3600)
    std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(b, sizeof b, "%ld:%02ld", s / 60, s % 60);
  return b;
}

/// A progress bar with an ETA on stderr: redrawn in place on a terminal, a line per tenth otherwise.
class Progress {
 public:
  explicit Progress(int total) : total_(total), tty_(::isatty(STDERR_FILENO) == 1), begin_(std::chrono::steady_clock::now()) {}
  void update(int done) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    const int step = std::max(1, total_ / 10);
    if (!tty_ && done != total_ && done / step == last_line_ / step) return;
    last_line_ = done;
    constexpr int kWidth = 30;
    const int filled = total_ > 0 ? kWidth * done / total_ : kWidth;
    const std::string bar = std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '.');
    const std::string eta = done > 0 ? clock_text(elapsed / done * (total_ - done)) : "?";
    std::fprintf(stderr, "%scampaign [%s] %d/%d %3d%%  elapsed %s  ETA %s%s", tty_ ? "\r" : "", bar.c_str(), done, total_,
                 total_ > 0 ? 100 * done / total_ : 100, clock_text(elapsed).c_str(), eta.c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  int total_;
  bool tty_;
  int last_line_ = -1;
  std::chrono::steady_clock::time_point begin_;
};

/// Runs the pending jobs on `jobs` workers; fills the report's counters.
void run_pool(const CampaignOptions& opt, const std::vector<int>& pending, CampaignReport& report) {
  std::vector<std::string> argv = opt.worker_argv;
  argv.push_back(opt.out_dir);
  const SignalGuard guard;
  std::vector<Worker> workers;
  const int n_workers = std::min<int>(opt.jobs, static_cast<int>(pending.size()));
  for (int i = 0; i < n_workers; ++i) workers.push_back(spawn_worker(argv));

  Progress progress(static_cast<int>(pending.size()));
  progress.update(0);
  size_t next = 0;
  int completed = 0;
  auto worker_lost = [&](Worker& w) {
    int status = 0;
    ::waitpid(w.pid, &status, 0);
    w.alive = false;
    if (w.job >= 0 && !g_interrupted) {
      report.failures.push_back("job " + std::to_string(w.job) + ": the worker exited (status " + std::to_string(status) + ")");
      ++completed;
    }
    w.job = -1;
  };
  auto dispatch = [&](Worker& w) {
    if (!w.alive || w.job >= 0 || next >= pending.size() || g_interrupted) return;
    w.job = pending[next++];
    if (!write_all(w.to_fd, std::to_string(w.job) + "\n")) {  // the worker is gone; its job goes to another
      --next;
      w.job = -1;
      worker_lost(w);
    }
  };
  for (Worker& w : workers) dispatch(w);

  while (!g_interrupted) {
    std::vector<pollfd> fds;
    std::vector<Worker*> polled;
    for (Worker& w : workers)
      if (w.alive && w.job >= 0) fds.push_back({w.from_fd, POLLIN, 0}), polled.push_back(&w);
    if (fds.empty()) break;
    const int ready = ::poll(fds.data(), fds.size(), 200);
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll failed: ") + std::strerror(errno));
    for (size_t i = 0; ready > 0 && i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *polled[i];
      char buf[4096];
      const ssize_t n = ::read(w.from_fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        worker_lost(w);
        continue;
      }
      w.buffer.append(buf, static_cast<size_t>(n));
      for (size_t eol; (eol = w.buffer.find('\n')) != std::string::npos;) {
        const std::string line = w.buffer.substr(0, eol);
        w.buffer.erase(0, eol + 1);
        std::istringstream in(line);
        std::string word;
        int job = -1;
        in >> word >> job;
        if (word == "ok") {
          double simulated_s = 0.0;
          in >> simulated_s;
          report.simulated_time_s += simulated_s;
          ++report.finished;
        } else {
          std::string message;
          std::getline(in, message);
          report.failures.push_back("job " + std::to_string(job) + " (approach " + std::to_string(opt.plan.approach_of(std::max(job, 0))) +
                                    ", run " + std::to_string(opt.plan.run_of(std::max(job, 0))) + "):" + message);
        }
        ++completed;
        w.job = -1;
        progress.update(completed);
        dispatch(w);
      }
    }
    if (std::none_of(workers.begin(), workers.end(), [](const Worker& w) { return w.alive; })) break;
  }
  progress.finish();
  report.interrupted = g_interrupted != 0;
  for (Worker& w : workers) {
    if (!w.alive) continue;
    ::close(w.to_fd);  // end of input: an idle worker exits
    if (report.interrupted) ::kill(w.pid, SIGTERM);
  }
  for (Worker& w : workers) {
    if (w.alive) ::waitpid(w.pid, nullptr, 0);
    if (!w.alive) ::close(w.to_fd);
    ::close(w.from_fd);
  }
  // A worker stopped mid-write leaves its temporary file; the run it belonged to is not done.
  for (const Worker& w : workers) {
    const std::string suffix = ".tmp." + std::to_string(w.pid);
    std::error_code ec;
    for (const auto& entry : fs::recursive_directory_iterator(opt.out_dir + "/runs", ec)) {
      const std::string p = entry.path().string();
      if (p.size() > suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0) fs::remove(entry.path(), ec);
    }
  }
  if (!report.interrupted && next < pending.size())
    report.failures.push_back(std::to_string(pending.size() - next) + " jobs not run: no worker left");
}

void write_plan(const std::string& dir, const CampaignPlan& plan) {
  const std::string path = dir + "/campaign.json";
  if (fs::exists(path)) {
    const CampaignPlan existing = load_plan(dir);
    if (existing.to_json() != plan.to_json())
      throw std::runtime_error("'" + dir +
                               "' holds a different campaign (its campaign.json differs from this command's plan); use another --out");
    return;
  }
  write_file_atomic(path, plan.to_json());
}

}  // namespace

void CampaignPlan::validate() const {
  if (runs < 1) throw std::invalid_argument("--runs = " + std::to_string(runs) + " must be >= 1");
  if (approaches.empty()) throw std::invalid_argument("--approaches must name at least one approach");
  for (size_t i = 0; i < approaches.size(); ++i) {
    if (approaches[i] < 1 || approaches[i] > 3)
      throw std::invalid_argument("approach " + std::to_string(approaches[i]) + " does not exist (1, 2 or 3)");
    if (std::count(approaches.begin(), approaches.end(), approaches[i]) > 1)
      throw std::invalid_argument("approach " + std::to_string(approaches[i]) + " is listed twice");
  }
  if (num_waypoints < 1) throw std::invalid_argument("--waypoints = " + std::to_string(num_waypoints) + " must be >= 1");
  if (!(max_time_s > 0.0) || !std::isfinite(max_time_s))
    throw std::invalid_argument("--max-time = " + std::to_string(max_time_s) + " must be > 0");
  human.validate();
  if (encounters < 0 || encounters > kMaxEncounters)
    throw std::invalid_argument("--encounters = " + std::to_string(encounters) + " must be in [0, " + std::to_string(kMaxEncounters) + "]");
  if (stop_ends.empty()) throw std::invalid_argument("an encounter campaign needs at least one stop end");
  for (size_t i = 0; i < stop_ends.size(); ++i)
    if (std::count(stop_ends.begin(), stop_ends.end(), stop_ends[i]) > 1)
      throw std::invalid_argument(std::string("stop end ") + robot::to_string(stop_ends[i]) + " is listed twice");
  encounter.validate();
}

std::string CampaignPlan::to_json() const {
  Json j;
  j["runs"] = runs;
  j["approaches"] = approaches;
  j["seed"] = seed;
  j["solver"] = safety::to_string(solver);
  j["stop_end"] = robot::to_string(stop_end);
  j["waypoints"] = num_waypoints;
  j["max_time_s"] = max_time_s;
  j["human"] = human_json(human);
  if (is_encounters()) {  // written only then, so that a comparison's plan reads as before
    j["encounters"] = encounters;
    Json ends = Json::array();
    for (robot::StopEnd e : stop_ends) ends.push_back(robot::to_string(e));
    j["stop_ends"] = ends;
    Json e;
    e["num_waypoints"] = encounter.num_waypoints;
    e["v_human_mps"] = encounter.v_human_mps;
    e["fast_one_in"] = encounter.fast_one_in;
    e["after_script_s"] = encounter.after_script_s;
    j["encounter"] = e;
  }
  return j.dump(2) + "\n";
}

CampaignPlan CampaignPlan::from_json(const std::string& text, const std::string& where) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": malformed JSON: " + e.what());
  }
  Reader r{where, ""};
  CampaignPlan p;
  try {
    p.runs = r.at(j, "runs").get<int>();
    p.approaches = r.at(j, "approaches").get<std::vector<int>>();
    p.seed = r.at(j, "seed").get<std::uint64_t>();
    const std::string solver = r.at(j, "solver").get<std::string>();
    if (solver != "exact" && solver != "ipopt") throw std::runtime_error(where + ": solver '" + solver + "' is not exact or ipopt");
    p.solver = solver == "exact" ? safety::StopSolver::kExact : safety::StopSolver::kIpopt;
    // Plans written before the option existed used the free end.
    const std::string stop_end = j.contains("stop_end") ? r.at(j, "stop_end").get<std::string>() : "free";
    if (stop_end != "free" && stop_end != "initial")
      throw std::runtime_error(where + ": stop_end '" + stop_end + "' is not free or initial");
    p.stop_end = stop_end == "initial" ? robot::StopEnd::kInitial : robot::StopEnd::kMinimumJerk;
    p.num_waypoints = r.at(j, "waypoints").get<int>();
    p.max_time_s = r.num(j, "max_time_s");
    p.human = human_from_json(r.at(j, "human"), r);
    if (j.contains("encounters")) {
      p.encounters = r.at(j, "encounters").get<int>();
      p.stop_ends.clear();
      for (const std::string& e : r.at(j, "stop_ends").get<std::vector<std::string>>()) {
        if (e != "free" && e != "initial") throw std::runtime_error(where + ": stop end '" + e + "' is not free or initial");
        p.stop_ends.push_back(e == "initial" ? robot::StopEnd::kInitial : robot::StopEnd::kMinimumJerk);
      }
      const Json& e = r.at(j, "encounter");
      p.encounter.num_waypoints = r.at(e, "num_waypoints", "encounter.").get<int>();
      p.encounter.v_human_mps = r.num(e, "v_human_mps", "encounter.");
      p.encounter.fast_one_in = r.num(e, "fast_one_in", "encounter.");
      p.encounter.after_script_s = r.num(e, "after_script_s", "encounter.");
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(where + ": field '" + r.field + "' has the wrong type: " + e.what());
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  return p;
}

SimConfig sim_config(const CampaignPlan& plan, int approach) {
  SimConfig c;
  c.supervisor.approach = static_cast<safety::Approach>(approach);
  c.supervisor.solver = plan.solver;
  c.supervisor.stop_time.stop_end = plan.stop_end;
  c.supervisor.separation.directed_speed = safety::default_directed_speed(c.supervisor.approach);
  c.human = plan.human;
  c.max_time_s = plan.max_time_s;
  return c;
}

Shard Shard::parse(const std::string& spec) {
  const auto bad = [&](const std::string& why) { return std::invalid_argument("--shard '" + spec + "': " + why); };
  const size_t slash = spec.find('/');
  if (slash == std::string::npos) throw bad("expected i/N, e.g. 1/4");
  Shard s;
  try {
    size_t used_i = 0, used_n = 0;
    const std::string i = spec.substr(0, slash), n = spec.substr(slash + 1);
    s.index = std::stoi(i, &used_i);
    s.count = std::stoi(n, &used_n);
    if (used_i != i.size() || used_n != n.size()) throw bad("expected i/N with two integers");
  } catch (const std::logic_error&) {
    throw bad("expected i/N with two integers");
  }
  if (s.count < 1) throw bad("N must be >= 1");
  if (s.index < 1 || s.index > s.count) throw bad("i must be in 1.." + std::to_string(s.count));
  return s;
}

std::vector<int> parse_approaches(const std::string& list) {
  std::vector<int> out;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item != "1" && item != "2" && item != "3")
      throw std::invalid_argument("--approaches '" + list + "': '" + item + "' is not an approach (1, 2 or 3)");
    const int a = std::stoi(item);
    if (std::find(out.begin(), out.end(), a) != out.end())
      throw std::invalid_argument("--approaches '" + list + "': approach " + item + " is listed twice");
    out.push_back(a);
  }
  if (out.empty()) throw std::invalid_argument("--approaches '" + list + "' names no approach");
  return out;
}

void CampaignOptions::validate() const {
  plan.validate();
  if (jobs < 1) throw std::invalid_argument("--jobs = " + std::to_string(jobs) + " must be >= 1");
  if (out_dir.empty()) throw std::invalid_argument("--out must name a folder");
  if (worker_argv.empty()) throw std::invalid_argument("no worker command");
}

CampaignPlan load_plan(const std::string& dir) {
  const std::string path = dir + "/campaign.json";
  if (!fs::is_regular_file(path)) throw std::runtime_error("'" + dir + "' is not a campaign folder (no campaign.json)");
  return CampaignPlan::from_json(read_file(path), path);
}

std::vector<session::RunRecord> load_runs(const std::string& dir, const CampaignPlan& plan) {
  std::vector<session::RunRecord> out;
  for (int job = 0; job < plan.num_jobs(); ++job) {
    const std::string path = run_path(dir, plan, job);
    if (!fs::exists(path)) continue;
    session::RunRecord r;
    r.job = job;
    session::metrics_from_json(read_file(path), path, r.info, r.metrics);
    if (r.info.approach != plan.approach_of(job) || r.info.run != plan.run_of(job) ||
        r.info.seed != static_cast<std::int64_t>(plan.task_seed(plan.run_of(job))) || r.info.solver != safety::to_string(plan.solver) ||
        r.info.stop_end != robot::to_string(plan.stop_end_of(job)))
      throw std::runtime_error(path + ": belongs to another campaign (approach " + std::to_string(r.info.approach) + ", run " +
                               std::to_string(r.info.run) + ", seed " + std::to_string(r.info.seed) + ", solver " + r.info.solver +
                               ", stop end " + r.info.stop_end + ")");
    out.push_back(std::move(r));
  }
  return out;
}

std::string summary_json(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs) {
  if (plan.is_encounters()) return encounter_summary_json(plan, runs);
  Json j;
  j["plan"] = Json::parse(plan.to_json());
  j["runs_expected"] = plan.num_jobs();
  j["runs_present"] = runs.size();
  j["complete"] = static_cast<int>(runs.size()) == plan.num_jobs();
  Json per = Json::array();
  for (int a : plan.approaches) {
    const std::vector<const session::RunRecord*> rs = runs_of(runs, a);
    Json s;
    s["approach"] = a;
    s["runs"] = rs.size();
    s["unfinished"] = std::count_if(rs.begin(), rs.end(), [](const session::RunRecord* r) { return !r->metrics.finished; });
    s["t_stop_s"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.t_stop_rms_s; }));
    Json r_sz = Json::array();
    for (int k = 0; k < robot::kNumCapsules; ++k)
      r_sz.push_back(stat_json(stat_over(rs, [k](const session::SessionMetrics& m) { return m.r_sz_rms_m[k]; })));
    s["r_sz_m"] = r_sz;
    s["t_time_s"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.t_time_s; }));
    s["r_idle_pct"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.r_idle_pct; }));
    s["c_act_ws_pct"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.c_act_ws_pct; }));
    s["r_stops"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return static_cast<double>(m.r_stops); }));
    int contacts = 0, clamped = 0;
    for (const session::RunRecord* r : rs) contacts += r->metrics.contacts_while_moving, clamped += r->metrics.tau_clamped_steps;
    s["contacts_while_moving"] = contacts;
    s["min_distance_m"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.min_distance_m; }));
    Json tau = Json::array();
    for (int i = 0; i < robot::kNumJoints; ++i)
      tau.push_back(stat_json(stat_over(rs, [i](const session::SessionMetrics& m) { return m.tau_stop_max_Nm[i]; })));
    s["tau_stop_max_Nm"] = tau;
    s["tau_clamped_steps"] = clamped;
    s["tracking_rms_rad"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.tracking_rms_rad; }));
    s["tracking_max_rad"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.tracking_max_rad; }));
    s["tracking_max_m"] = stat_json(stat_over(rs, [](const session::SessionMetrics& m) { return m.tracking_max_m; }));
    per.push_back(s);
  }
  j["approaches"] = per;
  return j.dump(2) + "\n";
}

std::string summary_markdown(const CampaignPlan& plan, const std::vector<session::RunRecord>& runs) {
  if (plan.is_encounters()) return encounter_summary_markdown(plan, runs);
  std::ostringstream md;
  md << "# Campaign summary\n\n"
     << plan.runs << " random tasks (seeds " << plan.seed << "–" << plan.task_seed(plan.runs - 1) << ", " << plan.num_waypoints
     << " way points each) per approach, Approach 1 solver `" << safety::to_string(plan.solver) << "`, stop end `"
     << robot::to_string(plan.stop_end) << "`; " << runs.size() << " of " << plan.num_jobs() << " simulations present"
     << (static_cast<int>(runs.size()) == plan.num_jobs() ? "" : " (INCOMPLETE)")
     << ".\nValues: mean ± standard deviation (minimum, maximum) over the simulations; t_s and r_sz are each "
        "simulation's RMS over its supervisor cycles (layout of the paper's Table 2).\n\n"
     << "| Approach | t_s [s] | r_sz,1 [m] | r_sz,2 [m] | r_sz,3 [m] | r_sz,4 [m] | T-TIME [s] | R-IDLE [%] | C-ACT-WS [%] | R-STOPS [no.] "
        "|\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int a : plan.approaches) {
    const std::vector<const session::RunRecord*> rs = runs_of(runs, a);
    md << "| (" << a << ") | " << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.t_stop_rms_s; }), 3);
    for (int k = 0; k < robot::kNumCapsules; ++k)
      md << " | " << cell(stat_over(rs, [k](const session::SessionMetrics& m) { return m.r_sz_rms_m[k]; }), 3);
    md << " | " << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.t_time_s; }), 2) << " | "
       << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.r_idle_pct; }), 1) << " | "
       << cell(stat_over(rs, [](const session::SessionMetrics& m) { return m.c_act_ws_pct; }), 1) << " | "
       << cell(stat_over(rs, [](const session::SessionMetrics& m) { return static_cast<double>(m.r_stops); }), 1) << " |\n";
  }
  md << "\n## Safety and tracking\n\n"
     << "| Approach | runs | unfinished | contacts while moving | min. distance [m] | max. tracking RMS [rad] | torque-clamped steps |"
     << " max. \\|τ\\| braking, joints 1–7 [Nm] |\n|---|---|---|---|---|---|---|---|\n";
  for (int a : plan.approaches) {
    const std::vector<const session::RunRecord*> rs = runs_of(runs, a);
    int unfinished = 0, contacts = 0, clamped = 0;
    for (const session::RunRecord* r : rs)
      unfinished += !r->metrics.finished, contacts += r->metrics.contacts_while_moving, clamped += r->metrics.tau_clamped_steps;
    md << "| (" << a << ") | " << rs.size() << " | " << unfinished << " | " << contacts << " | "
       << fmt(stat_over(rs, [](const session::SessionMetrics& m) { return m.min_distance_m; }).min, 3) << " | "
       << fmt(stat_over(rs, [](const session::SessionMetrics& m) { return m.tracking_rms_rad; }).max, 6) << " | " << clamped << " |";
    for (int i = 0; i < robot::kNumJoints; ++i)
      md << (i ? " / " : " ") << fmt(stat_over(rs, [i](const session::SessionMetrics& m) { return m.tau_stop_max_Nm[i]; }).max, 1);
    md << " |\n";
  }
  return md.str();
}

std::string write_summary(const std::string& dir, const robot::Model& model, const CampaignPlan& plan,
                          const std::vector<session::RunRecord>& runs, bool plots) {
  write_file_atomic(dir + "/summary.json", summary_json(plan, runs));
  write_file_atomic(dir + "/summary.md", summary_markdown(plan, runs));
  write_file_atomic(dir + "/runs.csv", runs_csv(runs));
  if (!plots || runs.empty()) return "";
  if (plan.is_encounters()) {
    std::vector<RunGroup> groups;
    for (const Group& g : groups_of(plan))
      groups.push_back({g.label(), [a = g.approach, e = std::string(robot::to_string(g.stop_end))](const session::RunRecord& r) {
                          return r.info.approach == a && r.info.stop_end == e;
                        }});
    return write_encounter_plots(dir, runs, groups, plan.encounter.v_human_mps);
  }
  return write_campaign_plots(dir, runs, plan.approaches, model.limits.tau_max_Nm);
}

void run_campaign_worker(const robot::Model& model, const std::string& dir, int in_fd, int out_fd) {
  const CampaignPlan plan = load_plan(dir);
  std::string buffer;
  char chunk[256];
  for (;;) {
    const size_t eol = buffer.find('\n');
    if (eol == std::string::npos) {
      const ssize_t n = ::read(in_fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return;
      buffer.append(chunk, static_cast<size_t>(n));
      continue;
    }
    const std::string line = buffer.substr(0, eol);
    buffer.erase(0, eol + 1);
    int job = -1;
    std::string reply;
    try {
      size_t used = 0;
      job = std::stoi(line, &used);
      if (used != line.size() || job < 0 || job >= plan.num_jobs()) throw std::invalid_argument(line);
    } catch (const std::logic_error&) {
      write_all(out_fd, "error -1 not a job of this campaign: '" + line + "'\n");
      continue;
    }
    try {
      const int run = plan.run_of(job), approach = plan.approach_of(job);
      session::RunInfo info;
      info.approach = approach;
      info.solver = safety::to_string(plan.solver);
      info.stop_end = robot::to_string(plan.stop_end_of(job));
      info.task = plan.is_encounters() ? "encounter" : "random";
      info.seed = static_cast<std::int64_t>(plan.task_seed(run));
      info.run = run;
      session::SessionResult result;
      std::string text;
      if (plan.is_encounters()) {
        const EncounterScene scene = make_encounter(model, plan.task_seed(run), plan.encounter);
        SimConfig config = encounter_config(scene, static_cast<safety::Approach>(approach), plan.stop_end_of(job));
        config.supervisor.solver = plan.solver;
        result = run_encounter(model, scene, config);
        Json j = Json::parse(session::metrics_to_json(info, result.metrics));
        j["encounter"] = Json::parse(encounter_json(scene));
        text = j.dump(2) + "\n";
      } else {
        safety::TaskGeneratorParams task_params;
        task_params.num_waypoints = plan.num_waypoints;
        const safety::GeneratedTask task = safety::generate_random_task(model, plan.task_seed(run), task_params);
        const robot::WaypointTrajectory trajectory(task.waypoints, task.t_wp_s);
        result = run_simulation(model, trajectory, sim_config(plan, approach));
        text = session::metrics_to_json(info, result.metrics);
      }
      const std::string path = run_path(dir, plan, job);
      std::error_code ec;
      fs::create_directories(fs::path(path).parent_path(), ec);
      write_file_atomic(path, text);
      char b[96];
      std::snprintf(b, sizeof b, "ok %d %.6f\n", job, result.metrics.t_time_s);
      reply = b;
    } catch (const std::exception& e) {
      std::string message = e.what();
      std::replace(message.begin(), message.end(), '\n', ' ');
      reply = "error " + std::to_string(job) + " " + message + "\n";
    }
    if (!write_all(out_fd, reply)) return;
  }
}

CampaignReport run_campaign(const robot::Model& model, const CampaignOptions& options) {
  options.validate();
  const auto begin = std::chrono::steady_clock::now();
  const CampaignPlan& plan = options.plan;
  session::ensure_writable_dir(options.out_dir);
  write_plan(options.out_dir, plan);
  for (int g = 0; g < std::min(plan.num_groups(), plan.num_jobs()); ++g) {
    std::error_code ec;
    fs::create_directories(options.out_dir + "/runs/" + group_name(plan, g), ec);
    if (ec) throw std::runtime_error("cannot create '" + options.out_dir + "/runs': " + ec.message());
  }

  CampaignReport report;
  std::vector<int> pending;
  for (int job = 0; job < plan.num_jobs(); ++job) {
    if (!options.shard.owns(job)) continue;
    ++report.jobs_in_shard;
    if (fs::exists(run_path(options.out_dir, plan, job)))
      ++report.already_done;
    else
      pending.push_back(job);
  }
  load_runs(options.out_dir, plan);  // reject bad files a resume would keep before running new ones
  if (!pending.empty()) run_pool(options, pending, report);

  const std::vector<session::RunRecord> runs = load_runs(options.out_dir, plan);
  report.complete = static_cast<int>(runs.size()) == plan.num_jobs();
  report.plot_warning = write_summary(options.out_dir, model, plan, runs, options.plots && !report.interrupted);
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return report;
}

MergeReport merge_campaigns(const robot::Model& model, const std::vector<std::string>& dirs, const std::string& out_dir, bool plots) {
  if (dirs.empty()) throw std::invalid_argument("campaign merge needs at least one folder");
  const CampaignPlan plan = load_plan(dirs.front());
  for (const std::string& d : dirs)
    if (load_plan(d).to_json() != plan.to_json())
      throw std::runtime_error("'" + d + "' holds a different campaign from '" + dirs.front() + "' (campaign.json differs)");
  session::ensure_writable_dir(out_dir);
  write_plan(out_dir, plan);
  MergeReport report;
  for (const std::string& d : dirs) {
    std::error_code ec;
    if (fs::equivalent(d, out_dir, ec)) continue;
    for (int job = 0; job < plan.num_jobs(); ++job) {
      const std::string src = run_path(d, plan, job), dst = run_path(out_dir, plan, job);
      if (!fs::exists(src)) continue;
      const std::string text = read_file(src);
      if (fs::exists(dst)) {
        if (read_file(dst) != text) throw std::runtime_error("'" + src + "' and '" + dst + "' differ: the same run gave different results");
        continue;
      }
      fs::create_directories(fs::path(dst).parent_path(), ec);
      write_file_atomic(dst, text);
      ++report.copied;
    }
  }
  const std::vector<session::RunRecord> runs = load_runs(out_dir, plan);
  report.runs = static_cast<int>(runs.size());
  report.complete = report.runs == plan.num_jobs();
  report.plot_warning = write_summary(out_dir, model, plan, runs, plots);
  return report;
}

}  // namespace dynzone::sim
