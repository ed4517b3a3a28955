#include "app/cli.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdlib>
#include <exception>
#include <iostream>

namespace dynzone::app {

std::string data_dir() {
  if (const char* env = std::getenv("DYNZONE_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return DYNZONE_DATA_DIR;
}
std::string default_urdf_path() { return data_dir() + "/robots/panda.urdf"; }
std::string default_params_path() { return data_dir() + "/robots/panda_params.yaml"; }

namespace {
std::atomic<bool> g_interrupt{false};
void on_interrupt(int) { g_interrupt.store(true); }
}  // namespace

const std::atomic<bool>& catch_interrupts() {
  g_interrupt = false;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  return g_interrupt;
}

int run(int argc, char** argv) {
  CLI::App app{"dynzone: dynamic safety zones for a Franka Emika Panda next to a human"};
  app.require_subcommand(1);
  add_robot_commands(app);
  add_sim_commands(app);
  add_session_commands(app);
  add_render_commands(app);
  add_calibrate_commands(app);
  add_task_commands(app);
  add_zones_commands(app);
  add_replay_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every other usage error exits 2, as documented.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "dynzone: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace dynzone::app
