// arcpilot: the host command line. Subcommands belong to their components; this
// file only assembles them.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "arcpilot/cli/blob_cmd.hpp"
#include "arcpilot/cli/budget_cmd.hpp"
#include "arcpilot/cli/campaign_cmd.hpp"
#include "arcpilot/cli/scenario_cmd.hpp"
#include "arcpilot/cli/sil_cmd.hpp"
#include "arcpilot/cli/train_cmd.hpp"
#include "arcpilot/tools/stop.hpp"

int main(int argc, char** argv) {
  // A signal stops a command in order: long loops poll the flag, outputs not
  // yet complete are removed, child processes are stopped (docs/SIL.md).
  arcpilot::tools::install_stop_signals();
  CLI::App app{"arcpilot: UAV target-tracking flight software, SIL harness and trainer"};
  app.require_subcommand(1);
  arcpilot::cli::add_scenario_commands(app);
  arcpilot::cli::add_blob_commands(app);
  arcpilot::cli::add_train_commands(app);
  arcpilot::cli::add_sil_commands(app);
  arcpilot::cli::add_campaign_commands(app);
  arcpilot::cli::add_budget_commands(app);
  // Handlers print their own one-line error and throw CLI::RuntimeError(code).
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "arcpilot: %s\n", e.what());
    return 1;
  }
  return 0;
}
