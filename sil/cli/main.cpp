// arcpilot: the host command line. Subcommands belong to their components; this
// file only assembles them.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "arcpilot/tools/stop.hpp"

#if ARCPILOT_CLI_SCENARIO
#include "arcpilot/cli/scenario_cmd.hpp"
#endif
#if ARCPILOT_CLI_BLOB
#include "arcpilot/cli/blob_cmd.hpp"
#endif
#if ARCPILOT_CLI_TRAIN
#include "arcpilot/cli/train_cmd.hpp"
#endif
#if ARCPILOT_CLI_SIL
#include "arcpilot/cli/sil_cmd.hpp"
#endif
#if ARCPILOT_CLI_BUDGET
#include "arcpilot/cli/budget_cmd.hpp"
#endif

int main(int argc, char** argv) {
  // A signal stops a command in order: long loops poll the flag, outputs not
  // yet complete are removed, child processes are stopped (docs/SIL.md).
  arcpilot::tools::install_stop_signals();
  CLI::App app{"arcpilot: UAV target-tracking flight software, SIL harness and trainer"};
  app.require_subcommand(1);
#if ARCPILOT_CLI_SCENARIO
  arcpilot::cli::add_scenario_commands(app);
#endif
#if ARCPILOT_CLI_BLOB
  arcpilot::cli::add_blob_commands(app);
#endif
#if ARCPILOT_CLI_TRAIN
  arcpilot::cli::add_train_commands(app);
#endif
#if ARCPILOT_CLI_SIL
  arcpilot::cli::add_sil_commands(app);
#endif
#if ARCPILOT_CLI_BUDGET
  arcpilot::cli::add_budget_commands(app);
#endif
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
