#include "arcpilot/target/budget.hpp"

#include "arcpilot/target/qemu_run.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "arcpilot/tools/files.hpp"

namespace arcpilot::target {

using tools::kShfAlloc;
using tools::kShtNobits;
namespace {

// Product flash and data RAM windows of toolchain/mps2-an386.ld, read from the
// image's own symbols so that the checker follows the linker script.
struct Windows {
  std::uint32_t flash_start, flash_size, ram_start = 0x20000000u, ram_size = 0x00400000u;
};

}  // namespace

const Budget* BudgetFile::find(const std::string& id) const {
  for (const auto& b : budgets)
    if (b.id == id) return &b;
  return nullptr;
}

namespace {

// A JSON input read whole through the shared checks ("PATH: is a directory, not ...").
std::string read_json_text(const std::filesystem::path& path, std::string_view kind) {
  return tools::read_input_text(path, kind, std::size_t{64} << 20);
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw tools::Error(path.string() + ": " + what);
}

}  // namespace

BudgetFile load_budgets(const std::filesystem::path& path) {
  const std::string in = read_json_text(path, "budgets file");
  BudgetFile out;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format") != "arcpilot-budgets" || j.at("version") != 1)
      fail(path, "not an arcpilot-budgets version 1 file");
    out.target_clock_hz = j.at("target_clock_hz").get<double>();
    for (const auto& e : j.at("budgets")) {
      Budget b;
      b.id = e.at("id").get<std::string>();
      b.what = e.at("what").get<std::string>();
      b.unit = e.at("unit").get<std::string>();
      if (e.contains("max")) b.max = e["max"].get<double>();
      if (e.contains("min")) b.min = e["min"].get<double>();
      if (e.contains("benchmark")) b.benchmark = e["benchmark"].get<std::string>();
      if (e.contains("counter")) b.counter = e["counter"].get<std::string>();
      if (!b.max && !b.min) fail(path, "budget " + b.id + " has neither max nor min");
      if (out.find(b.id) != nullptr) fail(path, "budget " + b.id + " declared twice");
      out.budgets.push_back(std::move(b));
    }
  } catch (const nlohmann::json::exception& e) {
    fail(path, e.what());
  }
  return out;
}

const std::vector<std::string>& heap_symbol_names() {
  static const std::vector<std::string> names = {"malloc",
                                                 "free",
                                                 "calloc",
                                                 "realloc",
                                                 "_malloc_r",
                                                 "_free_r",
                                                 "_calloc_r",
                                                 "_realloc_r",
                                                 "_sbrk",
                                                 "_sbrk_r",
                                                 "sbrk",
                                                 "__malloc_av_",
                                                 "_Znwj",
                                                 "_Znaj",
                                                 "_ZnwjRKSt9nothrow_t",
                                                 "_ZnajRKSt9nothrow_t",
                                                 "_ZnwjSt11align_val_t",
                                                 "_ZnajSt11align_val_t",
                                                 "_Znwm",
                                                 "_Znam"};
  return names;
}

ImageFigures measure_image(const tools::ElfImage& image) {
  const auto flash_start = image.symbol_value("__flash_start");
  const auto flash_size = image.symbol_value("__flash_size");
  const auto stack_size = image.symbol_value("__stack_size");
  if (!flash_start || !flash_size || !stack_size) {
    throw tools::Error("image lacks the __flash_start/__flash_size/__stack_size symbols of toolchain/mps2-an386.ld");
  }
  const Windows w{*flash_start, *flash_size};
  const auto in = [](std::uint32_t a, std::uint32_t start, std::uint32_t size) {
    return a >= start && std::uint64_t{a} < std::uint64_t{start} + size;
  };
  ImageFigures out;
  out.stack_reserved_bytes = *stack_size;
  for (const auto& s : image.sections()) {
    if ((s.flags & kShfAlloc) == 0 || s.size == 0) continue;
    const bool loaded = s.type != kShtNobits;
    if (loaded && in(s.load_addr, w.flash_start, w.flash_size)) {
      if (s.name == ".weights")
        out.weights_bytes += s.size;
      else
        out.code_flash_bytes += s.size;
    }
    if (in(s.addr, w.ram_start, w.ram_size) && s.name != ".stack") out.static_ram_bytes += s.size;
  }
  for (const auto& name : heap_symbol_names())
    if (image.has_defined_symbol(name)) out.heap_symbols.push_back(name);
  return out;
}

namespace {

// The rows of a Google Benchmark JSON file: `values(row, run, add)` calls
// add(key, value) for what a row gives (or throws). The median of repetitions
// wins over the first plain run; other aggregates (mean, stddev, cv) are read
// but kept out.
template <typename Values>
std::map<std::string, double> read_benchmark_rows(const std::filesystem::path& path, Values values) {
  const std::string in = read_json_text(path, "benchmark JSON file");
  std::map<std::string, double> out;
  try {
    const auto j = nlohmann::json::parse(in);
    std::map<std::string, double> plain, median;
    for (const auto& b : j.at("benchmarks")) {
      const std::string run = b.value("run_name", b.at("name").get<std::string>());
      const bool aggregate = b.value("run_type", "iteration") == "aggregate";
      const bool is_median = aggregate && b.value("aggregate_name", "") == "median";
      const auto add = [&](const std::string& key, double v) {
        if (is_median) {
          median[key] = v;
        } else if (!aggregate && !plain.contains(key)) {
          plain[key] = v;
        }
      };
      values(b, run, add);
    }
    out = plain;
    for (const auto& [k, v] : median) out[k] = v;
  } catch (const nlohmann::json::exception& e) {
    fail(path, e.what());
  }
  return out;
}

}  // namespace

std::map<std::string, double> read_benchmark_json(const std::filesystem::path& path) {
  return read_benchmark_rows(path, [&](const nlohmann::json& b, const std::string& run, const auto& add) {
    const std::string unit = b.value("time_unit", "ns");
    const double scale = unit == "ns" ? 1e-3 : unit == "us" ? 1.0 : unit == "ms" ? 1e3 : unit == "s" ? 1e6 : -1;
    if (scale < 0) fail(path, "unknown time_unit " + unit);
    add(run, b.at("cpu_time").get<double>() * scale);
  });
}

std::map<std::string, double> read_benchmark_counters(const std::filesystem::path& path) {
  static const std::set<std::string> kNotCounters{
      "name",           "run_name",      "run_type", "repetitions", "repetition_index", "threads",
      "iterations",     "real_time",     "cpu_time", "time_unit",   "family_index",     "per_family_instance_index",
      "aggregate_name", "aggregate_unit"};
  return read_benchmark_rows(path, [](const nlohmann::json& b, const std::string& run, const auto& add) {
    for (const auto& [key, value] : b.items()) {
      if (!kNotCounters.contains(key) && value.is_number()) add(run + "/" + key, value.template get<double>());
    }
  });
}

SelftestFigures selftest_figures(const SelftestLog& log) {
  if (!log.steps || !log.max_cycles || !log.stack_used) {
    throw tools::Error("self-test output has no CYCLES/STACK lines (no golden vectors, or the run stopped early)");
  }
  SelftestFigures out;
  out.max_step_instructions = static_cast<double>(*log.max_cycles) * kInstructionsPerSysTickCount;
  out.mean_step_instructions = *log.steps == 0 ? 0.0
                                               : static_cast<double>(*log.total_cycles) * kInstructionsPerSysTickCount /
                                                     static_cast<double>(*log.steps);
  out.stack_used_bytes = *log.stack_used;
  return out;
}

}  // namespace arcpilot::target
