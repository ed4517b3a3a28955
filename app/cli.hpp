#pragma once
// The `dynzone` command line: every subcommand is registered here and implemented in app/cmd_*.cpp.

#include <atomic>
#include <string>

namespace CLI {
class App;
}

namespace dynzone::app {

/// Parses the command line, runs the chosen subcommand and returns the process exit code.
/// Setup and input errors are caught here: the message goes to stderr as
/// "dynzone: error: ..." and the exit code is 1 (2 for command-line usage errors).
int run(int argc, char** argv);

/// Default locations of shipped data (the source tree's data/ folder, or $DYNZONE_DATA_DIR).
std::string data_dir();
std::string default_urdf_path();
std::string default_params_path();

/// From now on SIGINT and SIGTERM set the returned flag instead of ending the process, so a
/// session or driver ends at its next cycle and keeps what it has; the flag is cleared first.
const std::atomic<bool>& catch_interrupts();

// Registration of each command group; one file per group (app/cmd_<group>.cpp).
void add_robot_commands(CLI::App& app);
void add_sim_commands(CLI::App& app);
void add_session_commands(CLI::App& app);
void add_render_commands(CLI::App& app);
void add_calibrate_commands(CLI::App& app);
void add_task_commands(CLI::App& app);
void add_zones_commands(CLI::App& app);
void add_replay_commands(CLI::App& app);

}  // namespace dynzone::app
