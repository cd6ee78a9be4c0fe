// bcm: the command line of the bcm library. `bcm --help` lists subcommands.
#include <exception>
#include <iostream>

#include "bcm/core/error.h"
#include "bcm/core/version.h"

#include "command.h"

int main(int argc, char** argv) {
  CLI::App app{"bcm: a behavior cognitive map for service robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", bcm::VersionLine("bcm"));
  bcm::tools::CommandAction action;
  bcm::tools::AddSimulateCommand(app, &action);
  bcm::tools::AddHandCommand(app, &action);
  bcm::tools::AddPoseCommand(app, &action);
  bcm::tools::AddBodyCommand(app, &action);
  bcm::tools::AddSlamCommand(app, &action);
  bcm::tools::AddMotCommand(app, &action);             // after AddSlamCommand: adds to `eval`
  bcm::tools::AddRelocalizationCommand(app, &action);  // the same
  bcm::tools::AddSmoothCommand(app, &action);
  bcm::tools::AddMapCommand(app, &action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "error: " << e.what() << "\n"
              << "run 'bcm --help' for usage\n";
    return 2;
  }
  try {
    return action ? action() : 2;
  } catch (const bcm::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
