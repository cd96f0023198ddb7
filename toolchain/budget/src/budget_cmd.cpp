#include "arcpilot/cli/budget_cmd.hpp"

#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/target/budget.hpp"
#include "arcpilot/target/golden_writer.hpp"
#include "arcpilot/target/qemu_run.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/cli_int.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/image_flash.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::cli {
namespace {

using target::CheckRow;

struct Options {
  bool json = false;
  std::string image = ARCPILOT_DEFAULT_IMAGE;
  std::vector<std::string> blobs;
  std::vector<std::string> selftest_logs;
  std::vector<std::string> bench_json;
  std::string train_json;
  std::string budgets = ARCPILOT_DEFAULT_BUDGETS;
  std::string qemu = ARCPILOT_DEFAULT_QEMU;
  std::uint64_t seed = 1;
  std::size_t ticks = 300;
  std::size_t track_ticks = 200;
};

// A failure while a stop signal is pending (objcopy or QEMU got the terminal's
// SIGINT too) is reported as the stop it is.
[[noreturn]] void fail(const std::string& what, int code = 2) {
  const int sig = tools::stop_signal().load();
  std::fprintf(stderr, "arcpilot budget: %s%s\n", what.c_str(),
               sig != 0 ? (" (stopped by " + tools::signal_name(sig) + ")").c_str() : "");
  throw CLI::RuntimeError(sig != 0 ? tools::stopped_exit_code(sig) : code);
}

constexpr double kKiB = 1024.0;

// Input files, through the checks every command uses ("PATH: is a directory, not ...").
constexpr std::size_t kMaxTextInputBytes = std::size_t{64} << 20;

std::string read_text(const std::string& path, std::string_view kind) {
  return tools::read_input_text(path, kind, kMaxTextInputBytes);
}

// Between the steps that run other programs (objcopy, QEMU).
void check_stop() {
  if (tools::stop_signal().load() != 0) fail("the self-test runs did not finish");
}

using tools::AlignedBlob;  // the reader wants a 16-byte aligned base

void print_table(const std::vector<CheckRow>& rows) {
  std::printf("%-26s %10s %-7s %10s %-7s  %-6s %s\n", "budget", "figure", "", "limit", "", "status", "how");
  for (const auto& r : rows) {
    char fig[32] = "n/a", lim[32];
    if (r.value) std::snprintf(fig, sizeof fig, "%.3f", *r.value);
    if (r.budget.max)
      std::snprintf(lim, sizeof lim, "<= %g", *r.budget.max);
    else
      std::snprintf(lim, sizeof lim, ">= %g", *r.budget.min);
    const char* status = !r.value ? "-" : r.exceeded() ? "OVER" : "ok";
    std::printf("%-26s %10s %-7s %10s %-7s  %-6s %s\n", r.budget.id.c_str(), fig, r.budget.unit.c_str(), lim,
                r.budget.unit.c_str(), status, r.note.c_str());
  }
}

void run(const Options& o) {
  const target::BudgetFile budgets = target::load_budgets(o.budgets);
  std::vector<CheckRow> rows;
  for (const auto& b : budgets.budgets) rows.push_back({b, std::nullopt, "not measured here"});
  const auto row = [&](const std::string& id) -> CheckRow& {
    for (auto& r : rows)
      if (r.budget.id == id) return r;
    fail("toolchain budgets file lacks budget " + id);
  };
  const auto set_max = [&](const std::string& id, double v, const std::string& note) {
    auto& r = row(id);
    if (!r.value || v > *r.value) {
      r.value = v;
      r.note = note;
    }
  };
  nlohmann::json details = nlohmann::json::object();

  if (!o.image.empty()) {
    const auto image = tools::ElfImage::load(o.image);
    // Scratch images for the self-test runs: one private folder, removed however the run ends.
    std::optional<std::filesystem::path> scratch;
    struct RemoveScratch {
      std::optional<std::filesystem::path>& s;
      ~RemoveScratch() {
        std::error_code ec;
        if (s) std::filesystem::remove_all(*s, ec);
      }
    } remove_scratch{scratch};
    if (!o.qemu.empty()) {
      std::string tmpl = (std::filesystem::temp_directory_path() / "arcpilot-budget-XXXXXX").string();
      if (::mkdtemp(tmpl.data()) == nullptr)
        fail("cannot create a scratch folder " + tmpl + ": " + std::strerror(errno));
      scratch = tmpl;
    }
    const target::ImageFigures f = target::measure_image(image);
    details["image"] = {{"path", o.image},
                        {"code_flash_bytes", f.code_flash_bytes},
                        {"weights_bytes", f.weights_bytes},
                        {"static_ram_bytes", f.static_ram_bytes},
                        {"stack_reserved_bytes", f.stack_reserved_bytes},
                        {"heap_symbols", f.heap_symbols}};
    row("m4.static_ram").value = static_cast<double>(f.static_ram_bytes) / kKiB;
    row("m4.static_ram").note = ".data + .bss from the ELF section headers";
    row("m4.heap").value = static_cast<double>(f.heap_symbols.size());
    std::string names;
    for (const auto& n : f.heap_symbols) names += " " + n;
    row("m4.heap").note = f.heap_symbols.empty() ? "no allocator symbol in the symbol table" : "linked:" + names;

    // Flash per blob type: the image's code plus the blob that .weights would hold.
    std::vector<std::pair<std::string, std::vector<std::uint8_t>>> blobs;
    for (const auto& path : o.blobs) blobs.emplace_back(path, tools::read_blob_file(path));
    if (blobs.empty()) {
      // The image's own blob if it holds one; otherwise random-weight blobs of
      // both types (sizes and step cost do not depend on the weights' values).
      const auto w = image.section_bytes(".weights");
      std::vector<std::uint8_t> own(w.begin(), w.end());
      fw::BlobInfo info;
      if (fw::parse_blob(AlignedBlob(own).bytes(), info) == fw::BlobError::kOk) {
        blobs.emplace_back(o.image + ":.weights", std::move(own));
      } else {
        for (const auto type : {fw::NumberType::kF32, fw::NumberType::kFixed})
          blobs.emplace_back(std::string{"random "} + (type == fw::NumberType::kF32 ? "f32" : "fixed") +
                                 " blob, seed " + std::to_string(o.seed),
                             tools::make_random_blob(o.seed, type, arch::Algorithm::kArc));
      }
    }
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& [name, bytes] : blobs) {
      const AlignedBlob aligned(bytes);
      fw::BlobInfo info;
      const auto berr = fw::parse_blob(aligned.bytes(), info);
      if (berr != fw::BlobError::kOk) fail("blob " + name + " is not valid: " + fw::blob_error_message(berr));
      const bool f32 = info.number_type == fw::NumberType::kF32;
      const double kib = static_cast<double>(f.code_flash_bytes + bytes.size()) / kKiB;
      set_max(f32 ? "m4.flash.f32" : "m4.flash.fixed", kib,
              "code " + std::to_string(f.code_flash_bytes) + " B + blob " + std::to_string(bytes.size()) + " B");

      // Run the self-test with this blob for stack and step figures.
      if (o.qemu.empty()) continue;
      const auto flashed = *scratch / (f32 ? "f32.elf" : "fixed.elf");
      const auto golden = target::serialise_golden(target::make_budget_sequence(o.seed, o.ticks, o.track_ticks));
      tools::flash_blob_into_image(o.image, bytes, flashed);
      tools::patch_image_section(flashed, ".golden", "__golden_window_size", golden, flashed);
      check_stop();
      target::QemuOptions qo;
      qo.qemu = o.qemu;
      const target::QemuResult qr = target::run_image(flashed, qo);
      check_stop();
      const target::SelftestLog log = target::parse_selftest_log(qr.output);
      if (qr.exit_code != 0) fail("self-test with blob " + name + " exited " + std::to_string(qr.exit_code));
      const target::SelftestFigures sf = target::selftest_figures(log);
      const double ms = sf.max_step_instructions / budgets.target_clock_hz * 1e3;
      set_max("m4.control_step", ms,
              std::to_string(static_cast<long long>(sf.max_step_instructions)) + " instructions max (" +
                  (f32 ? "f32" : "fixed") + ", qemu -icount shift=0)");
      set_max(f32 ? "m4.step_instructions.f32" : "m4.step_instructions.fixed", sf.max_step_instructions,
              "qemu -icount shift=0, " + std::to_string(*log.steps) + " steps");
      set_max("m4.stack", static_cast<double>(sf.stack_used_bytes) / kKiB, "painted high-water mark, QEMU self-test");
      runs.push_back({{"blob", name},
                      {"number_type", f32 ? "f32" : "fixed"},
                      {"flash_bytes", f.code_flash_bytes + bytes.size()},
                      {"steps", *log.steps},
                      {"max_step_instructions", sf.max_step_instructions},
                      {"mean_step_instructions", sf.mean_step_instructions},
                      {"stack_used_bytes", sf.stack_used_bytes}});
    }
    details["selftest_runs"] = runs;
  }

  for (const auto& path : o.selftest_logs) {
    const std::string text = read_text(path, "self-test log");
    target::SelftestFigures sf;
    try {
      sf = target::selftest_figures(target::parse_selftest_log(text));
    } catch (const tools::Error& e) {
      fail(path + ": " + e.what());
    }
    set_max("m4.control_step", sf.max_step_instructions / budgets.target_clock_hz * 1e3,
            std::to_string(static_cast<long long>(sf.max_step_instructions)) + " instructions max (" + path + ")");
    set_max("m4.stack", static_cast<double>(sf.stack_used_bytes) / kKiB, "painted high-water mark (" + path + ")");
  }

  for (const auto& file : o.bench_json) {
    const std::map<std::string, double> us = target::read_benchmark_json(file);
    const std::map<std::string, double> counters = target::read_benchmark_counters(file);
    for (auto& r : rows) {
      if (r.budget.benchmark.empty()) continue;
      if (r.budget.counter.empty()) {
        if (const auto it = us.find(r.budget.benchmark); it != us.end()) {
          r.value = it->second;
          r.note = "cpu_time of " + r.budget.benchmark + " (" + file + ")";
        }
      } else if (const auto it = counters.find(r.budget.benchmark + "/" + r.budget.counter); it != counters.end()) {
        r.value = it->second;
        r.note = r.budget.counter + " of " + r.budget.benchmark + " (" + file + ")";
      }
    }
  }
  if (!o.train_json.empty()) {
    // `arcpilot train --json` of a 300-episode ARC run.
    const std::string text = read_text(o.train_json, "arcpilot train --json output");
    try {
      const auto j = nlohmann::json::parse(text);
      if (j.at("algo") != "arc" || j.at("episodes") != 300) fail(o.train_json + " is not a 300-episode ARC run");
      for (auto& r : rows) {
        if (r.budget.id != "trainer.arc_300_episodes") continue;
        r.value = j.at("wall_seconds").get<double>();
        r.note = "wall_seconds of " + o.train_json;
      }
    } catch (const nlohmann::json::exception& e) {
      fail(o.train_json + ": " + e.what());
    }
  }

  std::vector<std::string> over;
  for (const auto& r : rows)
    if (r.exceeded()) over.push_back(r.budget.id);
  if (o.json) {
    nlohmann::json out;
    out["ok"] = over.empty();
    out["details"] = details;
    out["budgets"] = nlohmann::json::array();
    for (const auto& r : rows) {
      nlohmann::json e = {{"id", r.budget.id}, {"what", r.budget.what}, {"unit", r.budget.unit}, {"note", r.note}};
      e["value"] = r.value ? nlohmann::json(*r.value) : nlohmann::json(nullptr);
      if (r.budget.max) e["max"] = *r.budget.max;
      if (r.budget.min) e["min"] = *r.budget.min;
      e["status"] = !r.value ? "not_measured" : r.exceeded() ? "exceeded" : "ok";
      out["budgets"].push_back(e);
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    print_table(rows);
  }
  if (!over.empty()) {
    std::string list;
    for (const auto& id : over) list += (list.empty() ? "" : ", ") + id;
    fail(std::to_string(over.size()) + " budget(s) exceeded: " + list, 1);
  }
}

}  // namespace

void add_budget_commands(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("budget", "Check the SPEC section 6 budgets; non-zero exit when one is exceeded");
  cmd->add_flag("--json", opt->json, "JSON output");
  cmd->add_option("--image", opt->image, "Cortex-M4F image (ELF); empty to skip")->capture_default_str();
  cmd->add_option("--blob", opt->blobs, "weight blob to size and run in the image (repeatable: f32 and fixed)");
  cmd->add_option("--selftest-log", opt->selftest_logs, "saved self-test output (QEMU -icount shift=0)");
  cmd->add_option(
      "--bench-json", opt->bench_json,
      "Google Benchmark JSON (arcpilot-bench, trainer-bench, sil-bench --benchmark_format=json); repeatable");
  cmd->add_option("--train-json", opt->train_json, "`arcpilot train --json` output of a 300-episode ARC run");
  cmd->add_option("--budgets", opt->budgets, "budgets file")->capture_default_str();
  cmd->add_option("--qemu", opt->qemu, "qemu-system-arm; empty to skip the self-test runs")->capture_default_str();
  cmd->add_option("--seed", opt->seed, "seed of the self-test sensor sequence")
      ->capture_default_str()
      ->transform(tools::integer_in<std::uint64_t>());
  cmd->add_option("--ticks", opt->ticks, "length of the self-test sensor sequence")
      ->transform(tools::integer_in(std::size_t{1}, std::size_t{target::golden::kMaxRecords / 2}))
      ->capture_default_str();
  cmd->add_option("--track-ticks", opt->track_ticks,
                  "length of the capture-and-orbit sequence after it (TRACK steps; 0: none)")
      ->transform(tools::integer_in(std::size_t{0}, std::size_t{target::golden::kMaxRecords / 2 - 1}))
      ->capture_default_str();
  // Bad input anywhere in the run (tools::Error): one line, exit 2.
  cmd->callback([opt] {
    try {
      run(*opt);
    } catch (const tools::Error& e) {
      fail(e.what());
    }
  });
}

}  // namespace arcpilot::cli
