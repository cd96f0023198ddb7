#include "arcpilot/sil/campaign_file.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <queue>
#include <set>
#include <utility>

#include "arcpilot/fw/blob.hpp"
#include "arcpilot/tools/aligned_blob.hpp"
#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/sha256.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/toml_read.hpp"

namespace arcpilot::sil {

namespace fs = std::filesystem;
namespace tr = world::toml_read;

namespace {

constexpr std::string_view kFormat = "arcpilot-campaign";
constexpr std::string_view kFamilyPrefix = "family:";

struct Entry {
  std::string text;
  const toml::node* at;
};

// A string, or a non-empty array of strings; each entry at most once.
std::vector<Entry> string_list(const toml::node& n, std::string_view key) {
  std::vector<Entry> out;
  std::string quoted(1, '\'');  // built step by step: GCC 12's -Wrestrict misfires on "'" + std::string
  quoted.append(key).push_back('\'');
  const auto add = [&](const toml::node& e) {
    if (!e.is_string() || e.as_string()->get().empty()) tr::fail(e, quoted + " entries must be non-empty strings");
    const std::string s = e.as_string()->get();
    for (const Entry& prev : out) {
      if (prev.text == s) tr::fail(e, quoted + " lists \"" + s + "\" twice");
    }
    out.push_back({s, &e});
  };
  if (const toml::array* a = n.as_array()) {
    if (a->empty()) tr::fail(n, quoted + " must not be empty");
    for (const toml::node& e : *a) add(e);
  } else if (n.is_string()) {
    add(n);
  } else {
    tr::fail(n, quoted + " must be a string or an array of strings");
  }
  return out;
}

std::int64_t integer_in(const toml::node& n, std::string_view what, std::int64_t lo, std::int64_t hi) {
  if (!n.is_integer() || n.as_integer()->get() < lo || n.as_integer()->get() > hi) {
    tr::fail(n, std::string(what) + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  }
  return n.as_integer()->get();
}

bool parse_u64(std::string_view s, std::int64_t& out) {
  if (s.empty() || s.size() > 18 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return false;
  }
  return std::from_chars(s.data(), s.data() + s.size(), out).ec == std::errc{};
}

CampaignBlob load_blob(const Entry& e, const fs::path& base) {
  CampaignBlob b{e.text, fs::path(e.text).is_absolute() ? fs::path(e.text) : base / e.text};
  try {
    const auto bytes = tools::read_blob_file(b.path.string());
    fw::BlobInfo info;
    const fw::BlobError err = fw::parse_blob(tools::AlignedBlob(bytes).bytes(), info);
    if (err != fw::BlobError::kOk)
      tr::fail(*e.at, "blob " + b.path.string() + " rejected: " + fw::blob_error_message(err));
  } catch (const tr::LineError&) {
    throw;
  } catch (const tools::Error& ex) {
    tr::fail(*e.at, std::string("blob: ") + ex.what());
  }
  return b;
}

// "family:NAME:A..B", "family:NAME:moving:A..B" (or a single seed A): one
// generated layout per seed in the range.
void add_family(const Entry& e, std::vector<CampaignScenario>& out) {
  std::vector<std::string> parts;
  std::string_view rest = std::string_view(e.text).substr(kFamilyPrefix.size());
  for (std::size_t colon; (colon = rest.find(':')) != std::string_view::npos; rest.remove_prefix(colon + 1)) {
    parts.emplace_back(rest.substr(0, colon));
  }
  parts.emplace_back(rest);
  const std::string usage =
      "scenario \"" + e.text + "\": expected family:NAME:FIRST..LAST or family:NAME:moving:FIRST..LAST";
  if (parts.size() != 2 && !(parts.size() == 3 && parts[1] == "moving")) tr::fail(*e.at, usage);
  const auto family = world::parse_family(parts[0]);
  if (!family) {
    std::string names;
    for (world::Family f : world::kAllFamilies) {
      names += names.empty() ? "" : ", ";
      names += std::string(world::family_name(f));
    }
    tr::fail(*e.at, "scenario \"" + e.text + "\": unknown family '" + parts[0] + "' (families: " + names + ")");
  }
  const bool moving = parts.size() == 3;
  const std::string& range = parts.back();
  const std::size_t dots = range.find("..");
  std::int64_t first = 0, last = 0;
  const bool ok = dots == std::string::npos
                      ? parse_u64(range, first) && (last = first, true)
                      : parse_u64(range.substr(0, dots), first) && parse_u64(range.substr(dots + 2), last);
  if (!ok) tr::fail(*e.at, usage + " (FIRST, LAST: seeds, non-negative integers)");
  if (last < first) tr::fail(*e.at, "scenario \"" + e.text + "\": the seed range is empty (" + range + ")");
  if (last - first + 1 > kCampaignMaxFamilyLayouts) {
    tr::fail(*e.at, "scenario \"" + e.text + "\": " + std::to_string(last - first + 1) + " layouts (at most " +
                        std::to_string(kCampaignMaxFamilyLayouts) + " per entry)");
  }
  const std::string stem = std::string(kFamilyPrefix) + parts[0] + (moving ? ":moving:" : ":");
  for (std::int64_t s = first; s <= last; ++s) {
    world::Rng rng(static_cast<std::uint64_t>(s));
    CampaignScenario c;
    c.label = stem + std::to_string(s);
    try {
      c.layout = world::generate_layout(*family, moving, rng);
    } catch (const tools::Error& ex) {
      tr::fail(*e.at, c.label + ": " + ex.what());
    }
    c.layout.name = c.label;
    out.push_back(std::move(c));
  }
}

// A shipped name ("env7"), else a scenario file relative to the campaign file.
CampaignScenario load_scenario_entry(const Entry& e, const fs::path& base) {
  const fs::path given(e.text);
  const bool plain = e.text.find('/') == std::string::npos && given.extension().empty();
  std::error_code ec;
  fs::path file = given.is_absolute() ? given : base / given;
  if (plain) {
    const fs::path shipped = world::scenario_dir() / (e.text + ".toml");
    if (fs::is_regular_file(shipped, ec)) {
      file = shipped;
    } else if (!fs::exists(file, ec)) {
      std::string names;
      for (const std::string& n : world::shipped_scenarios()) {
        names += names.empty() ? "" : ", ";
        names += n;
      }
      tr::fail(*e.at, "scenario \"" + e.text + "\": no shipped scenario of that name (" + names +
                          ") and no such file in " + base.string());
    }
  }
  CampaignScenario c{e.text, {}};
  try {
    c.layout = world::load_scenario(file);
  } catch (const tools::Error& ex) {
    tr::fail(*e.at, "scenario \"" + e.text + "\": " + ex.what());
  }
  return c;
}

Campaign parse(const toml::table& root, const fs::path& base) {
  tr::check_header(root, kFormat, kCampaignVersion);
  tr::check_keys(root,
                 {"format", "version", "name", "description", "seed", "episodes", "unit_episodes", "blobs", "scenarios",
                  "dynamics", "mode", "shield", "tracker", "faults"},
                 "the file");
  Campaign c;
  c.name = tr::text_value(tr::require(root, "name", "the file"), "name", kCampaignNameMaxBytes, true);
  if (const toml::node* d = root.get("description")) (void)tr::text_value(*d, "description", 256, false);
  c.seed = static_cast<std::uint64_t>(
      integer_in(tr::require(root, "seed", "the file"), "seed", 0, std::numeric_limits<std::int64_t>::max()));
  c.episodes = static_cast<std::uint32_t>(
      integer_in(tr::require(root, "episodes", "the file"), "episodes", 1, kCampaignMaxEpisodes));
  if (const toml::node* u = root.get("unit_episodes")) {
    c.unit_episodes = static_cast<std::uint32_t>(integer_in(*u, "unit_episodes", 1, kCampaignMaxEpisodes));
  }
  for (const Entry& e : string_list(tr::require(root, "blobs", "the file"), "blobs"))
    c.blobs.push_back(load_blob(e, base));
  const toml::node& scen = tr::require(root, "scenarios", "the file");
  for (const Entry& e : string_list(scen, "scenarios")) {
    if (e.text.starts_with(kFamilyPrefix)) {
      add_family(e, c.scenarios);
    } else {
      c.scenarios.push_back(load_scenario_entry(e, base));
    }
  }
  std::set<std::string> seen;
  for (const CampaignScenario& s : c.scenarios) {
    if (!seen.insert(s.label).second) tr::fail(scen, "'scenarios' gives the layout \"" + s.label + "\" twice");
  }
  for (const Entry& e : string_list(tr::require(root, "dynamics", "the file"), "dynamics")) {
    DynamicsKind k;
    if (!parse_dynamics(e.text, k)) tr::fail(*e.at, "dynamics must be kinematic or ode, not \"" + e.text + "\"");
    c.dynamics.push_back(k);
  }
  if (const toml::node* m = root.get("mode")) {
    for (const Entry& e : string_list(*m, "mode")) {
      EvalMode mode;
      if (!parse_mode(e.text, mode)) tr::fail(*e.at, "mode must be capture or tracking, not \"" + e.text + "\"");
      c.modes.push_back(mode);
    }
  } else {
    c.modes.push_back(EvalMode::kCapture);
  }
  if (const toml::node* t = root.get("tracker")) {
    c.tracker_axis = true;
    c.trackers.clear();
    for (const Entry& e : string_list(*t, "tracker")) {
      fw::TrackerKind k;
      if (!fw::parse_tracker(e.text, k)) tr::fail(*e.at, "tracker must be orbit or policy, not \"" + e.text + "\"");
      c.trackers.push_back(k);
    }
  }
  if (const toml::node* n = root.get("shield")) {
    c.shields.clear();
    for (const Entry& e : string_list(*n, "shield")) {
      if (e.text != "on" && e.text != "off") tr::fail(*e.at, "shield must be on or off, not \"" + e.text + "\"");
      c.shields.push_back(e.text == "on");
    }
  }
  if (const toml::node* f = root.get("faults")) {
    c.faults_axis = true;
    c.faults.clear();
    c.fault_labels.clear();
    for (const Entry& e : string_list(*f, "faults")) {
      FaultSpec spec;
      try {
        spec = parse_fault_spec(e.text);
      } catch (const tools::Error& ex) {
        std::string why = ex.what();
        if (why.starts_with("--faults: ")) why = why.substr(10);
        tr::fail(*e.at, "faults \"" + e.text + "\": " + why);
      }
      for (std::size_t i = 0; i < c.faults.size(); ++i) {
        if (c.faults[i] == spec) {
          tr::fail(*e.at,
                   "faults \"" + e.text + "\" is the same as \"" + c.fault_labels[i] + "\" (" + spec.text() + ")");
        }
      }
      c.faults.push_back(spec);
      c.fault_labels.push_back(e.text);
    }
  }
  const std::size_t cells = c.blobs.size() * c.scenarios.size() * c.dynamics.size() * c.modes.size() *
                            c.trackers.size() * c.shields.size() * c.faults.size();
  if (cells > kCampaignMaxCells) {
    tr::fail(scen, std::to_string(cells) + " cells (at most " + std::to_string(kCampaignMaxCells) + ")");
  }
  for (std::size_t b = 0; b < c.blobs.size(); ++b) {
    for (std::size_t s = 0; s < c.scenarios.size(); ++s) {
      for (DynamicsKind d : c.dynamics) {
        for (EvalMode m : c.modes) {
          for (fw::TrackerKind t : c.trackers) {
            for (const bool on : c.shields) {
              for (std::size_t f = 0; f < c.faults.size(); ++f) c.cells.push_back({b, s, d, m, t, on, f});
            }
          }
        }
      }
    }
  }
  const std::uint64_t per_cell = (c.episodes + c.unit_episodes - 1) / c.unit_episodes;
  if (per_cell * c.cells.size() > kCampaignMaxUnits) {
    const toml::node* at = root.get("unit_episodes") ? root.get("unit_episodes") : root.get("episodes");
    tr::fail(*at, std::to_string(per_cell * c.cells.size()) + " work units (at most " +
                      std::to_string(kCampaignMaxUnits) + "): raise unit_episodes");
  }
  for (std::size_t i = 0; i < c.cells.size(); ++i) {
    for (std::uint32_t b = 0; b < c.episodes; b += std::min(c.unit_episodes, c.episodes - b)) {
      c.units.push_back({i, b, b + std::min(c.unit_episodes, c.episodes - b)});
    }
  }
  return c;
}

}  // namespace

std::string Campaign::cell_label(std::size_t i) const {
  const CampaignCell& c = cells.at(i);
  std::string s = "blob=" + blobs[c.blob].label + " scenario=" + scenarios[c.scenario].label +
                  " dynamics=" + dynamics_name(c.dynamics) + " mode=" + mode_name(c.mode) +
                  " shield=" + (c.shield ? "on" : "off");
  if (tracker_axis) s += std::string(" tracker=") + fw::tracker_name(c.tracker);
  if (faults_axis) s += " faults=" + fault_labels[c.faults];
  return s;
}

Campaign load_campaign_text(std::string_view text, std::string_view name, const fs::path& base) {
  Campaign c = tr::parse_text(text, name, kCampaignMaxFileBytes, "campaign file",
                              [&](const toml::table& root) { return parse(root, base); });
  c.file = fs::path(name);
  c.sha256 = tools::sha256_hex(text);
  return c;
}

Campaign load_campaign(const fs::path& file) {
  const std::string text = tools::read_input_text(file, "campaign file", kCampaignMaxFileBytes);
  return load_campaign_text(text, file.string(), fs::absolute(file).parent_path());
}

Shard parse_shard(std::string_view text) {
  const std::size_t slash = text.find('/');
  std::int64_t k = 0, n = 0;
  if (slash == std::string_view::npos || !parse_u64(text.substr(0, slash), k) ||
      !parse_u64(text.substr(slash + 1), n)) {
    throw tools::Error("--shard: expected k/N with whole numbers, 1 <= k <= N (e.g. 2/4), got '" + std::string(text) +
                       "'");
  }
  if (n < 1 || n > kMaxShards) {
    throw tools::Error("--shard: N must be in 1.." + std::to_string(kMaxShards) + ", got '" + std::string(text) + "'");
  }
  if (k < 1 || k > n)
    throw tools::Error("--shard: k must be in 1.." + std::to_string(n) + ", got '" + std::string(text) + "'");
  return {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(n)};
}

double unit_cost(const Campaign& c, const WorkUnit& u) {
  const CampaignCell& cell = c.cells.at(u.cell);
  return static_cast<double>(u.end - u.begin) * (cell.dynamics == DynamicsKind::kOde ? kUnitCostOde : 1.0) *
         (cell.mode == EvalMode::kTracking ? kUnitCostTracking : 1.0) *
         (c.faults[cell.faults].any() ? kUnitCostFaults : 1.0);
}

std::vector<std::size_t> shard_units(const Campaign& c, Shard shard) {
  std::vector<std::size_t> order(c.units.size());
  for (std::size_t u = 0; u < order.size(); ++u) order[u] = u;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return unit_cost(c, c.units[a]) > unit_cost(c, c.units[b]); });
  // (load, shard): the least loaded shard on top, the lower index on a tie.
  using Load = std::pair<double, std::uint32_t>;
  std::priority_queue<Load, std::vector<Load>, std::greater<>> loads;
  for (std::uint32_t k = 1; k <= shard.count; ++k) loads.push({0.0, k});
  std::vector<std::size_t> out;
  for (const std::size_t u : order) {
    auto [load, k] = loads.top();
    loads.pop();
    if (k == shard.index) out.push_back(u);
    loads.push({load + unit_cost(c, c.units[u]), k});
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace arcpilot::sil
