// arcpilot-fw: the firmware as a Linux process (SIL over a CAN transport).
//   arcpilot-fw --bus SPEC --flash FILE [--status-period-ms N] [--log-level L] [--tracker orbit|policy]
//               [--controller policy|rule] [--shield on|off]
// Exit codes: 0 stopped by SIGINT/SIGTERM; 2 bad command line; 3 the bus cannot
// be opened; 4 the flash file cannot be read or exceeds the partition. A flash
// file whose blob is rejected is not an exit: the firmware stays in BOOT, says
// why on stderr and in its status frames, and keeps answering on the bus.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "arcpilot/fw/controller.hpp"
#include "arcpilot/fw/flight_app.hpp"
#include "arcpilot/fw/version.hpp"
#include "arcpilot/hal/linux/bus.hpp"
#include "arcpilot/hal/linux/platform.hpp"
#include "arcpilot/tools/cli_int.hpp"

namespace {

constexpr int kExitInternal = 1;  // an exception nothing else caught
constexpr int kExitUsage = 2;
constexpr int kExitBus = 3;
constexpr int kExitFlash = 4;

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a pending poll returns at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

// Static: the flash buffer is a fixed 256 KiB partition, and the controller
// reads the weights in place for the life of the process.
arcpilot::hal::host::FileWeightStorage g_flash;

}  // namespace

// Whatever escapes (std::bad_alloc, a library throwing) ends the process with a
// message and kExitInternal, not std::terminate.
int main(int argc, char** argv) try {
  namespace host = arcpilot::hal::host;
  namespace fw = arcpilot::fw;
  using arcpilot::hal::LogLevel;

  CLI::App app{"arcpilot-fw: the arcpilot flight firmware as a Linux process"};
  std::string bus_spec;
  std::string flash_path;
  unsigned status_period_ms = 100;
  // The level is read as text and mapped afterwards: a CLI11 transformer over the
  // uint8_t enum would print (and cut) its values as characters.
  std::string level_name = "info";
  std::string tracker_name = "orbit";
  std::string controller_name = "policy";
  std::string shield_name = "on";
  const std::map<std::string, LogLevel> levels{
      {"error", LogLevel::kError}, {"warn", LogLevel::kWarn}, {"info", LogLevel::kInfo}, {"debug", LogLevel::kDebug}};
  app.add_option("--bus", bus_spec, "CAN transport: socketcan:IFACE, unix:PATH, slcan:PATH or loopback")->required();
  app.add_option("--flash", flash_path, "emulated flash partition holding the weight blob")->required();
  app.add_option("--status-period-ms", status_period_ms, "heartbeat period of the status frames, 0 = off")
      ->transform(arcpilot::tools::integer_in(0u, 60000u));
  app.add_option("--log-level", level_name, "error, warn, info or debug")
      ->check(CLI::IsMember({"error", "warn", "info", "debug"}))
      ->capture_default_str();
  app.add_option("--tracker", tracker_name, "who flies after capture: orbit (rule-based standoff) or policy")
      ->check(CLI::IsMember({"orbit", "policy"}))
      ->capture_default_str();
  app.add_option("--controller", controller_name,
                 "who flies to the target: policy (the blob's network) or rule (the rule controller)")
      ->check(CLI::IsMember({"policy", "rule"}))
      ->capture_default_str();
  app.add_option("--shield", shield_name,
                 "the shield: on (the policy flies only what the rule's guard admits; the default) or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return kExitUsage;
  }

  host::StderrLog log("arcpilot-fw", levels.at(level_name));
  std::string error;
  if (!g_flash.load(flash_path, error)) {
    std::fprintf(stderr, "arcpilot-fw: %s\n", error.c_str());
    return kExitFlash;
  }
  auto bus = host::open_bus(bus_spec, error);  // FlightApp::init sets its filter
  if (!bus) {
    std::fprintf(stderr, "arcpilot-fw: %s\n", error.c_str());
    return kExitBus;
  }
  install_signal_handlers();

  host::MonotonicClock clock;
  static fw::Controller controller(&clock);
  fw::TrackerKind tracker = fw::TrackerKind::kOrbit;
  (void)fw::parse_tracker(tracker_name, tracker);  // checked by IsMember above
  controller.set_tracker(tracker);
  fw::ControllerKind pilot = fw::ControllerKind::kPolicy;
  (void)fw::parse_controller(controller_name, pilot);  // checked by IsMember above
  controller.set_controller(pilot);
  controller.set_shield(shield_name == "on");
  fw::FlightAppConfig config;
  config.status_period_us = status_period_ms * 1000u;
  fw::FlightApp flight(*bus, clock, log, controller, config);
  const std::string hello = std::string("arcpilot-fw ") + fw::version() + ": bus " + bus->spec() + ", flash " +
                            flash_path + " (" + std::to_string(g_flash.weights().size()) + " bytes)";
  log.write(LogLevel::kInfo, hello.c_str());
  (void)flight.init(g_flash.weights());

  while (g_stop_signal == 0) flight.poll();

  const auto& d = flight.decoder().counters();
  const std::string bye = std::string("stopping on ") + (g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM") + " after " +
                          std::to_string(flight.counters().syncs) + " SYNCs (" + std::to_string(d.syncs_stale) +
                          " stale), " + std::to_string(d.rejected()) + " frames rejected";
  log.write(LogLevel::kInfo, bye.c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "arcpilot-fw: %s\n", e.what());
  return kExitInternal;
}
