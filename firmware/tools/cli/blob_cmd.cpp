#include "arcpilot/cli/blob_cmd.hpp"

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "arcpilot/tools/blob_tools.hpp"
#include "arcpilot/tools/cli_int.hpp"
#include "arcpilot/tools/error.hpp"
#include "arcpilot/tools/files.hpp"
#include "arcpilot/tools/image_flash.hpp"
#include "arcpilot/tools/stop.hpp"

namespace arcpilot::cli {
namespace {

using fw::BlobError;

[[noreturn]] void fail(const std::string& what, int code) {
  std::fprintf(stderr, "arcpilot blob: %s\n", what.c_str());
  throw CLI::RuntimeError(code);
}

// Runs `step`; its tools::Error becomes a one-line failure with `code`.
template <typename F>
auto checked(int code, F&& step) {
  try {
    return step();
  } catch (const tools::Stopped& e) {
    fail(std::string(e.what()) + "; nothing written", tools::stopped_exit_code(e.sig));
  } catch (const tools::Error& e) {
    fail(e.what(), code);
  }
}

// Last check before an output is committed: a stop signal leaves nothing behind.
void commit_point() {
  checked(1, [] { tools::throw_if_stopped(); });
}

constexpr const char* kTensorNames[arch::kTensorCount] = {"lstm_wx",  "lstm_wh",  "lstm_b",   "dense1_w", "dense1_b",
                                                          "dense2_w", "dense2_b", "dense3_w", "dense3_b"};
constexpr const char* kActNames[fw::kActPointCount] = {"input",  "gate_pre", "cell",   "hidden",
                                                       "dense1", "dense2",   "out_pre"};

const char* type_name(fw::NumberType t) { return t == fw::NumberType::kF32 ? "f32" : "fixed"; }

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

tools::Bytes load(const std::string& path) {
  return checked(2, [&] { return tools::read_blob_file(path); });
}

fw::BlobInfo parse_or_fail(const std::string& path, const tools::Bytes& b) {
  fw::BlobInfo info;
  const BlobError e = fw::parse_blob(b, info);
  if (e != BlobError::kOk) fail(path + ": " + fw::blob_error_message(e) + " (" + fw::blob_error_name(e) + ")", 2);
  return info;
}

nlohmann::ordered_json info_json(const fw::BlobInfo& i) {
  nlohmann::ordered_json j;
  j["format_version"] = i.format_version;
  j["number_type"] = type_name(i.number_type);
  j["algorithm"] = arch::algorithm_name(i.algorithm);
  j["policy_params"] = i.policy_params;
  j["total_size"] = i.total_size;
  j["crc32"] = hex32(i.crc32);
  j["layout_hash"] = hex32(i.layout_hash);
  j["seed"] = i.seed;
  j["episodes"] = i.episodes;
  std::string tag;
  for (const auto c : i.tag) {
    if (c == 0) break;
    tag.push_back(static_cast<char>(c));
  }
  j["tag"] = tag;
  j["params"] = {{"speed_mps", i.params.speed_mps},
                 {"dt_s", i.params.dt_s},
                 {"action_max_rad", i.params.action_max_rad},
                 {"d0_norm_m", i.params.d0_norm_m},
                 {"ray_range_m", i.params.ray_range_m},
                 {"lat_acc_limit_mps2", i.params.lat_acc_limit_mps2},
                 {"lat_jerk_limit_mps2", i.params.lat_jerk_limit_mps2},
                 {"shield_chord_clear_m", i.params.shield_chord_clear_m},
                 {"shield_orbit_clear_m", i.params.shield_orbit_clear_m},
                 {"shield_lookahead_ticks", i.params.shield_lookahead_ticks},
                 {"shield_hold_steps", i.params.shield_hold_steps}};
  nlohmann::ordered_json w, a;
  for (std::size_t k = 0; k < arch::kTensorCount; ++k) w[kTensorNames[k]] = i.q.weight[k];
  for (std::size_t k = 0; k < fw::kActPointCount; ++k) a[kActNames[k]] = i.q.act[k];
  j["q_formats"] = {{"weights", w}, {"activations", a}};
  return j;
}

struct NewOpts {
  bool random = false;
  std::uint64_t seed = 1;
  std::string type = "f32";
  std::string algo = "arc";
  std::string out;
};
struct FileOpts {
  std::string in;
  bool json = false;
  std::string out;
  std::string calib;
};

}  // namespace

CLI::App* blob_subcommand(CLI::App& app) {
  for (auto* s : app.get_subcommands([](CLI::App*) { return true; })) {
    if (s->get_name() == "blob") return s;
  }
  auto* blob = app.add_subcommand("blob", "Weight blobs: create, verify, inspect, quantise");
  blob->require_subcommand(1);
  return blob;
}

void add_blob_commands(CLI::App& app) {
  CLI::App* blob = blob_subcommand(app);

  auto nopt = std::make_shared<NewOpts>();
  auto* cnew = blob->add_subcommand("new", "Write a new blob (random Glorot weights, for tests and benchmarks)");
  cnew->add_flag("--random", nopt->random, "Random weights (the only source so far)")->required();
  cnew->add_option("--seed", nopt->seed, "Seed of the weights and of the calibration windows")
      ->transform(tools::integer_in<std::uint64_t>());
  cnew->add_option("--type", nopt->type, "Number type")->check(CLI::IsMember({"f32", "fixed"}));
  cnew->add_option("--algo", nopt->algo, "Network")->check(CLI::IsMember({"arc", "ddpg"}));
  cnew->add_option("--out", nopt->out, "Output file")->required();
  cnew->callback([nopt] {
    const auto type = nopt->type == "f32" ? fw::NumberType::kF32 : fw::NumberType::kFixed;
    const auto algo = nopt->algo == "arc" ? arch::Algorithm::kArc : arch::Algorithm::kDdpg;
    checked(2, [&] { tools::check_output_file(nopt->out); });
    const auto b = checked(1, [&] { return tools::make_random_blob(nopt->seed, type, algo); });
    commit_point();
    checked(1, [&] { tools::write_file(nopt->out, b); });
    fw::BlobInfo info;
    if (fw::parse_blob(b, info) != BlobError::kOk) fail(nopt->out + ": the blob just written does not parse", 1);
    std::printf("%s: %s %s blob, %zu bytes, crc32 %s\n", nopt->out.c_str(), nopt->algo.c_str(), nopt->type.c_str(),
                b.size(), hex32(info.crc32).c_str());
  });

  auto vopt = std::make_shared<FileOpts>();
  auto* cver = blob->add_subcommand("verify", "Check a blob as the firmware does; exit 0 only when valid");
  cver->add_option("file", vopt->in, "Blob file")->required();
  cver->callback([vopt] {
    const auto b = load(vopt->in);
    const auto info = parse_or_fail(vopt->in, b);
    std::printf("%s: valid (%s %s, crc32 %s)\n", vopt->in.c_str(), arch::algorithm_name(info.algorithm),
                type_name(info.number_type), hex32(info.crc32).c_str());
  });

  auto iopt = std::make_shared<FileOpts>();
  auto* cinfo = blob->add_subcommand("info", "Print a valid blob's header");
  cinfo->add_option("file", iopt->in, "Blob file")->required();
  cinfo->add_flag("--json", iopt->json, "JSON output");
  cinfo->callback([iopt] {
    const auto b = load(iopt->in);
    const auto j = info_json(parse_or_fail(iopt->in, b));
    if (iopt->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    for (const auto& [k, v] : j.items())
      std::printf("%-15s %s\n", k.c_str(), v.is_string() ? v.get<std::string>().c_str() : v.dump().c_str());
  });

  auto qopt = std::make_shared<FileOpts>();
  auto* cq =
      blob->add_subcommand("quantize", "Convert an f32 blob to fixed point (Q formats from weights and activations)");
  cq->add_option("in", qopt->in, "f32 blob")->required();
  cq->add_option("--out", qopt->out, "Output fixed blob")->required();
  cq->add_option("--calib", qopt->calib, "Calibration windows: one per line, 60 numbers, oldest observation first");
  cq->callback([qopt] {
    const auto b = load(qopt->in);
    std::vector<fw::ObsWindow> calib;
    if (!qopt->calib.empty()) calib = checked(2, [&] { return tools::read_calibration_file(qopt->calib); });
    checked(2, [&] { tools::check_output_file(qopt->out); });
    const auto r = tools::quantize_blob(b, calib);
    if (r.error != BlobError::kOk) {
      fail(qopt->in + ": " +
               (r.error == BlobError::kBadNumberType ? std::string("not an f32 blob")
                                                     : std::string(fw::blob_error_message(r.error))),
           2);
    }
    commit_point();
    checked(1, [&] { tools::write_file(qopt->out, r.blob); });
    std::printf("%s: fixed blob, %zu bytes, %zu calibration windows + 4096 random\n", qopt->out.c_str(), r.blob.size(),
                calib.size());
  });

  struct ShieldOpts {
    std::string in, out;
    float chord = 0, orbit = 0;
    std::uint16_t lookahead = 0, hold = 0;
    bool chord_given = false, orbit_given = false, lookahead_given = false, hold_given = false;
  };
  auto sopt = std::make_shared<ShieldOpts>();
  auto* cs = blob->add_subcommand(
      "shield", "Write the blob as format v2 with these shield parameters (the rest as the input has them)");
  cs->add_option("in", sopt->in, "Blob (v1: the shield defaults are its values)")->required();
  cs->add_option("--out", sopt->out, "Output v2 blob")->required();
  cs->add_option("--chord-clear", sopt->chord, "Guard clearance along the tick's chord, m (0..50)")
      ->each([sopt](const std::string&) { sopt->chord_given = true; });
  cs->add_option("--orbit-clear", sopt->orbit, "Guard clearance of the escape orbit, m (0..50)")
      ->each([sopt](const std::string&) { sopt->orbit_given = true; });
  cs->add_option("--lookahead", sopt->lookahead, "Longest straight run before the escape orbit, ticks (0..20)")
      ->transform(tools::integer_in<std::uint16_t>())
      ->each([sopt](const std::string&) { sopt->lookahead_given = true; });
  cs->add_option("--hold", sopt->hold, "Admitted steps in a row before the policy flies again (0..1000)")
      ->transform(tools::integer_in<std::uint16_t>())
      ->each([sopt](const std::string&) { sopt->hold_given = true; });
  cs->callback([sopt] {
    const auto b = load(sopt->in);
    fw::FlightParams p = parse_or_fail(sopt->in, b).params;
    if (sopt->chord_given) p.shield_chord_clear_m = sopt->chord;
    if (sopt->orbit_given) p.shield_orbit_clear_m = sopt->orbit;
    if (sopt->lookahead_given) p.shield_lookahead_ticks = sopt->lookahead;
    if (sopt->hold_given) p.shield_hold_steps = sopt->hold;
    checked(2, [&] { tools::check_output_file(sopt->out); });
    const auto r = tools::set_shield_params(b, p);
    if (r.error != BlobError::kOk) fail(std::string(fw::blob_error_message(r.error)) + "; nothing written", 2);
    commit_point();
    checked(1, [&] { tools::write_file(sopt->out, r.blob); });
    fw::BlobInfo info;
    (void)fw::parse_blob(r.blob, info);
    std::printf("%s: v2 blob, shield chord %.2f m, orbit %.2f m, look-ahead %u ticks, hold %u steps, crc32 %s\n",
                sopt->out.c_str(), static_cast<double>(p.shield_chord_clear_m),
                static_cast<double>(p.shield_orbit_clear_m), static_cast<unsigned>(p.shield_lookahead_ticks),
                static_cast<unsigned>(p.shield_hold_steps), hex32(info.crc32).c_str());
  });

  struct FlashOpts {
    std::string image, blob, out;
  };
  auto fopt = std::make_shared<FlashOpts>();
  auto* cf = blob->add_subcommand("flash", "Patch a blob into a Cortex-M4F image's .weights section, verified");
  cf->add_option("--image", fopt->image, "Existing image (arcpilot-fw-mps2-an386.elf)")->required();
  cf->add_option("--blob", fopt->blob, "Blob to flash")->required();
  cf->add_option("--out", fopt->out, "Patched image (written only once verified)")->required();
  cf->callback([fopt] {
    const auto b = load(fopt->blob);
    const fw::BlobInfo info = parse_or_fail(fopt->blob, b);
    checked(2, [&] {
      tools::check_input_file(fopt->image, "ELF image");
      tools::check_output_file(fopt->out);
    });
    commit_point();
    checked(1, [&] { tools::flash_blob_into_image(fopt->image, b, fopt->out); });
    std::printf("%s: %s %s blob, crc32 %s, flashed and read back\n", fopt->out.c_str(), type_name(info.number_type),
                arch::algorithm_name(info.algorithm), hex32(info.crc32).c_str());
  });
}

}  // namespace arcpilot::cli
