// The `bcm` command line: each subcommand registers itself with CLI11 and
// returns its exit code. Errors are thrown and mapped in main():
// bcm::InputError and CLI11 parse errors -> "error: ..." and exit 2, any
// other exception -> exit 1.
#ifndef BCM_TOOLS_COMMAND_H_
#define BCM_TOOLS_COMMAND_H_

#include <functional>
#include <memory>

#include <CLI/CLI.hpp>

namespace bcm::tools {

// A subcommand's action, run after parsing when it was selected.
using CommandAction = std::function<int()>;

// Each Add*Command adds a subcommand to `app` and stores its action in
// `*action` (set only when that subcommand is selected, via a callback).

// `bcm simulate` (tools/simulate_command.cc).
void AddSimulateCommand(CLI::App& app, CommandAction* action);

// `bcm pose` (tools/pose_command.cc).
void AddPoseCommand(CLI::App& app, CommandAction* action);

// `bcm hand eval` (tools/hand_command.cc).
void AddHandCommand(CLI::App& app, CommandAction* action);

// `bcm body train` / `bcm body eval` (tools/body_command.cc).
void AddBodyCommand(CLI::App& app, CommandAction* action);

// `bcm slam` and `bcm eval slam` (tools/slam_command.cc).
void AddSlamCommand(CLI::App& app, CommandAction* action);

// `bcm eval mot` (tools/mot_command.cc): adds `mot` to the `eval`
// subcommand made by AddSlamCommand, so it must be called after it.
void AddMotCommand(CLI::App& app, CommandAction* action);

// `bcm eval relocalization` (tools/relocalization_command.cc): adds to the
// `eval` subcommand made by AddSlamCommand, so it must be called after it.
void AddRelocalizationCommand(CLI::App& app, CommandAction* action);

// `bcm smooth` (tools/smooth_command.cc).
void AddSmoothCommand(CLI::App& app, CommandAction* action);

// `bcm map render | query | eval` (tools/map_command.cc).
void AddMapCommand(CLI::App& app, CommandAction* action);

}  // namespace bcm::tools

#endif  // BCM_TOOLS_COMMAND_H_
