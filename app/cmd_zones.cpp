// `dynzone zones static [--json]`: Approach 3's static ISO/TS 15066 zones with every term.
#include "app/cli.hpp"
#include "robot/model.hpp"
#include "safety/static_zones.hpp"
#include "safety/supervisor.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace dynzone::app {

void add_zones_commands(CLI::App& app) {
  CLI::App* zones = app.add_subcommand("zones", "Safety zone sizes");
  zones->require_subcommand(1);
  struct Options {
    double t_reaction_s = 0.005;
    double v_human_mps = 1.6;
    double xi_m = 0.0;
    double t_stop_wc_s = 0.40;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* fixed = zones->add_subcommand("static", "Approach 3: static ISO/TS 15066 zones, every term printed");
  fixed->add_option("--t-reaction", opt->t_reaction_s, "reaction time t_r [s]")->capture_default_str();
  fixed->add_option("--v-human", opt->v_human_mps, "human speed v_h [m/s] (ISO 13855)")->capture_default_str();
  fixed->add_option("--xi", opt->xi_m, "uncertainty xi [m] (C + Z_d + Z_r, calibration error)")->capture_default_str();
  fixed->add_option("--t-stop-wc", opt->t_stop_wc_s, "worst-case stop time t_s,wc [s]")->capture_default_str();
  fixed->add_flag("--json", opt->json, "print JSON");
  fixed->callback([opt] {
    // Plausibility (docs/parameters.md): beyond these the zones cover the room. The lower bounds are
    // SeparationParams::validate()'s.
    const auto at_most = [](const char* option, double v, double hi, const char* unit) {
      if (!(v <= hi)) {
        std::ostringstream text;
        text << option << " = " << v << " " << unit << " exceeds the plausible " << hi << " " << unit;
        throw std::runtime_error(text.str());
      }
    };
    at_most("--t-reaction", opt->t_reaction_s, 1.0, "s");
    at_most("--v-human", opt->v_human_mps, 10.0, "m/s");
    at_most("--xi", opt->xi_m, 1.0, "m");
    at_most("--t-stop-wc", opt->t_stop_wc_s, 10.0, "s");
    const robot::Model m = robot::load_model(default_urdf_path(), default_params_path());
    // The zones the supervisor applies: the ISO terms over its reaction horizon of two periods.
    safety::SeparationParams sep;
    sep.t_reaction_s = safety::kReactionHorizonPeriods * opt->t_reaction_s;
    sep.v_human_mps = opt->v_human_mps;
    sep.xi_m = opt->xi_m;
    const auto terms = safety::static_zones(m, sep, opt->t_stop_wc_s);
    if (opt->json) {
      nlohmann::json j;
      j["t_reaction_s"] = opt->t_reaction_s;
      j["reaction_horizon_s"] = sep.t_reaction_s;
      j["v_human_mps"] = sep.v_human_mps;
      j["t_stop_wc_s"] = opt->t_stop_wc_s;
      j["xi_m"] = sep.xi_m;
      for (int k = 0; k < robot::kNumCapsules; ++k) {
        const auto& z = terms[k];
        j["zones"].push_back({{"capsule", m.capsules[k].name},
                              {"v_robot_max_mps", z.v_robot_max_mps},
                              {"r_v_m", z.r_v_m},
                              {"S_h_m", z.S_h_m},
                              {"S_r_m", z.S_r_m},
                              {"S_s_m", z.S_s_m},
                              {"xi_m", z.xi_m},
                              {"r_sz_m", z.r_sz_m}});
      }
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("Approach 3, static zones (ISO/TS 15066 5.5.4, constant-speed form; docs/parameters.md)\n");
    std::printf("  t_r = %.3f s (reaction horizon T_r = 2 t_r = %.3f s, docs/safety.md), v_h = %.2f m/s, t_s,wc = %.2f s, xi = %.3f m\n",
                opt->t_reaction_s, sep.t_reaction_s, sep.v_human_mps, opt->t_stop_wc_s, sep.xi_m);
    std::printf("  S_h = v_h (T_r + t_s,wc); S_r = v_r,max T_r; S_s = v_r,max t_s,wc / 2; r_SZ = r_v + S_h + S_r + S_s + xi\n\n");
    std::printf("  %-14s %14s %8s %8s %8s %8s %8s %9s\n", "capsule", "v_r,max [m/s]", "r_v [m]", "S_h [m]", "S_r [m]", "S_s [m]", "xi [m]",
                "r_SZ [m]");
    for (int k = 0; k < robot::kNumCapsules; ++k) {
      const auto& z = terms[k];
      std::printf("  %-14s %14.3f %8.3f %8.3f %8.4f %8.3f %8.3f %9.3f\n", m.capsules[k].name.c_str(), z.v_robot_max_mps, z.r_v_m, z.S_h_m,
                  z.S_r_m, z.S_s_m, z.xi_m, z.r_sz_m);
    }
  });
}

}  // namespace dynzone::app
