// The budget checker behind `arcpilot budget`: SPEC §6 budgets from
// toolchain/budgets.json, figures measured from the image (ELF sections and
// symbols), from self-test runs under QEMU, and from Google Benchmark JSON.
// Bad input throws tools::Error with a one-line message.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "arcpilot/target/selftest_log.hpp"
#include "arcpilot/tools/elf_image.hpp"
#include "arcpilot/tools/error.hpp"

namespace arcpilot::target {

struct Budget {
  // benchmark: the Google Benchmark run measuring it; counter: its user counter to
  // read (e.g. ticks_per_second), else its CPU time per iteration in us.
  std::string id, what, unit, benchmark, counter;
  std::optional<double> max, min;
};

struct BudgetFile {
  double target_clock_hz = 0;
  std::vector<Budget> budgets;
  const Budget* find(const std::string& id) const;
};

BudgetFile load_budgets(const std::filesystem::path& path);

// What the ELF says. Flash is every loaded byte in product flash (code, read-only
// data, the .data load image, .weights); .golden is a test fixture outside it.
struct ImageFigures {
  std::uint64_t code_flash_bytes = 0;  // product flash without .weights
  std::uint64_t weights_bytes = 0;     // .weights as it is in the image
  std::uint64_t static_ram_bytes = 0;  // .data + .bss (+ any other RAM section but the stack)
  std::uint64_t stack_reserved_bytes = 0;
  std::vector<std::string> heap_symbols;  // allocator functions found in the symbol table
};

ImageFigures measure_image(const tools::ElfImage& image);

// Symbols whose presence means a heap is linked.
const std::vector<std::string>& heap_symbol_names();

// Benchmark name -> per-iteration CPU time in microseconds (the median aggregate
// when repetitions were run, else the single run).
std::map<std::string, double> read_benchmark_json(const std::filesystem::path& path);
// "run name/counter" -> the counter's value (the median aggregate when repetitions ran).
std::map<std::string, double> read_benchmark_counters(const std::filesystem::path& path);

// Figures from one self-test run: worst step, stack high-water mark.
struct SelftestFigures {
  double max_step_instructions = 0;
  double mean_step_instructions = 0;
  std::uint64_t stack_used_bytes = 0;
};
SelftestFigures selftest_figures(const SelftestLog& log);

struct CheckRow {
  Budget budget;
  std::optional<double> value;
  std::string note;  // how it was measured, or why not
  bool exceeded() const {
    return value && ((budget.max && *value > *budget.max) || (budget.min && *value < *budget.min));
  }
};

}  // namespace arcpilot::target
