// The `afada` command line: thin wiring from subcommands to the library.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "app/experiment_command.hpp"
#include "app/net_command.hpp"
#include "app/parking_command.hpp"
#include "app/routing_command.hpp"
#include "app/run_command.hpp"
#include "core/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"afada: cells that map the floor and guide map-less vehicles (AFADA), coupled to SUMO"};
  app.set_version_flag("--version", std::string("afada ") + AFADA_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  afada::add_routing_command(app, exit_code);
  afada::add_run_command(app, exit_code);
  afada::add_net_command(app, exit_code);
  afada::add_parking_command(app, exit_code);
  afada::add_experiment_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; real usage errors exit 2,
    // like every other bad input.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "afada: error: " << e.what() << " (see afada --help)\n";
    return 2;
  } catch (const afada::InputError& e) {
    std::cerr << "afada: error: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "afada: error: " << e.what() << '\n';
    return 1;
  }
  return exit_code;
}
