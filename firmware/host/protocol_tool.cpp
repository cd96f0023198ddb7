// arcpilot-protocol: the code's message table as a DBC file, as JSON, and as
// sample frames, so that tools and tests can check one against the other.
//   arcpilot-protocol dbc       > firmware/protocol/arcpilot.dbc
//   arcpilot-protocol json      the table, field by field
//   arcpilot-protocol samples   encoded frames with their raw and physical values
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "arcpilot/fw/can_codec.hpp"

namespace proto = arcpilot::fw::proto;
using arcpilot::fw::FwState;

namespace {

int decimals(std::uint32_t den) {
  int n = 0;
  while (den > 1) {
    den /= 10;
    ++n;
  }
  return n;
}

// raw / den written exactly (den is a power of ten), without trailing zeros.
std::string decimal(std::int64_t raw, std::uint32_t den) {
  const bool neg = raw < 0;
  const auto mag = static_cast<unsigned long long>(neg ? -raw : raw);
  char buf[48];
  const int places = decimals(den);
  int n = std::snprintf(buf, sizeof buf, "%s%llu", neg ? "-" : "", mag / den);
  if (places > 0 && mag % den != 0) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), ".%0*llu", places, mag % den);
    while (buf[n - 1] == '0') buf[--n] = '\0';
  }
  return buf;
}

const char* node_name(proto::Node n) { return n == proto::Node::kSil ? "SIL" : "FW"; }
const char* receiver(proto::Node n) { return n == proto::Node::kSil ? "FW" : "SIL"; }

constexpr const char* kStateNames[] = {"BOOT", "STANDBY", "ACTIVE", "FAILSAFE"};

// Appends pieces one by one (GCC 12 warns falsely on chains of string operator+).
void put(std::string& out, std::initializer_list<std::string_view> parts) {
  for (std::string_view p : parts) out.append(p);
}

std::string dbc() {
  std::string out;
  put(out, {"VERSION \"arcpilot-protocol-1\"\n\n\n"});
  put(out, {"NS_ :\n\tNS_DESC_\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\n"});
  put(out, {"BS_:\n\n", "BU_: SIL FW\n\n"});
  for (const auto& m : proto::kMessages) {
    put(out,
        {"\nBO_ ", std::to_string(m.id), " ", m.name, ": ", std::to_string(m.dlc), " ", node_name(m.sender), "\n"});
    for (const auto& s : proto::signals_of(m)) {
      put(out, {" SG_ ", s.name, " : ", std::to_string(8 * s.byte), "|", std::to_string(8 * s.size), "@1",
                s.is_signed ? "-" : "+", " (", decimal(1, s.den), ",0) [", decimal(s.raw_min, s.den), "|",
                decimal(s.raw_max, s.den), "] \"", s.unit, "\" ", receiver(m.sender), "\n"});
    }
  }
  put(out, {"\n\nCM_ \"arcpilot CAN protocol: generated from firmware/include/arcpilot/fw/protocol.hpp by "
            "arcpilot-protocol dbc\";\n"});
  for (const auto& m : proto::kMessages) {
    put(out, {"CM_ BO_ ", std::to_string(m.id), " \"", m.comment, "\";\n"});
    for (const auto& s : proto::signals_of(m)) {
      put(out, {"CM_ SG_ ", std::to_string(m.id), " ", s.name, " \"", s.comment, "\";\n"});
    }
  }
  for (const auto& [msg, sig] : {std::pair{proto::id::kCommand, "Mode"}, std::pair{proto::id::kStatus, "State"}}) {
    put(out, {"VAL_ ", std::to_string(msg), " ", sig});
    for (int v = 0; v < 4; ++v) put(out, {" ", std::to_string(v), " \"", kStateNames[v], "\""});
    put(out, {" ;\n"});
  }
  put(out, {"VAL_ ", std::to_string(proto::id::kFlight), " Mode 0 \"APPROACH\" 1 \"TRACK\" ;\n"});
  put(out, {"VAL_ ", std::to_string(proto::id::kFlight),
            " Pilot 0 \"POLICY\" 1 \"ORBIT\" 2 \"ESCAPE\" 3 \"RULE\" 4 \"OVERRIDE\" ;\n"});
  put(out, {"VAL_ ", std::to_string(proto::id::kShield), " State 0 \"IDLE\" 1 \"PASS\" 2 \"OVERRIDE\" ;\n"});
  put(out, {"VAL_ ", std::to_string(proto::id::kShield),
            " Reason 0 \"NONE\" 1 \"NON_FINITE\" 2 \"CHORD\" 3 \"NO_ESCAPE\" 4 \"HOLD\" ;\n"});
  return out;
}

nlohmann::json table() {
  nlohmann::json msgs = nlohmann::json::array();
  for (const auto& m : proto::kMessages) {
    nlohmann::json sigs = nlohmann::json::array();
    for (const auto& s : proto::signals_of(m)) {
      sigs.push_back({{"name", s.name},
                      {"start_bit", 8 * s.byte},
                      {"length", 8 * s.size},
                      {"signed", s.is_signed},
                      {"factor", decimal(1, s.den)},
                      {"offset", "0"},
                      {"min", decimal(s.raw_min, s.den)},
                      {"max", decimal(s.raw_max, s.den)},
                      {"raw_min", s.raw_min},
                      {"raw_max", s.raw_max},
                      {"unit", s.unit},
                      {"comment", s.comment}});
    }
    msgs.push_back({{"name", m.name},
                    {"id", m.id},
                    {"dlc", m.dlc},
                    {"sender", node_name(m.sender)},
                    {"comment", m.comment},
                    {"signals", sigs}});
  }
  return msgs;
}

nlohmann::json sample(const arcpilot::hal::CanFrame& f) {
  const proto::MessageDef* def = nullptr;
  const proto::DecodeStatus st = proto::validate(f, def);
  nlohmann::json data = nlohmann::json::array();
  for (int i = 0; i < f.dlc; ++i) data.push_back(f.data[i]);
  nlohmann::json values = nlohmann::json::object();
  if (st == proto::DecodeStatus::kOk) {
    for (const auto& s : proto::signals_of(*def)) {
      const std::int64_t raw = proto::read_raw(f, s);
      values[s.name] = {{"raw", raw}, {"phys", decimal(raw, s.den)}, {"phys_float", proto::to_physical(s, raw)}};
    }
  }
  return {{"id", f.id}, {"data", data}, {"valid", st == proto::DecodeStatus::kOk}, {"values", values}};
}

nlohmann::json samples() {
  nlohmann::json out = nlohmann::json::array();
  arcpilot::hal::CanFrame f;
  auto add = [&](proto::EncodeStatus) { out.push_back(sample(f)); };
  add(proto::encode(proto::NavMsg{65535, -3.1416f, 3.0f}, f));
  add(proto::encode(proto::NavMsg{12, 1.234567f, 99.99999f}, f));
  add(proto::encode(proto::TargetMsg{1, 3.1416f, 707.1068f}, f));
  add(proto::encode(proto::TargetMsg{2, -0.000001f, 0.0f}, f));
  add(proto::encode(proto::RangesMsg{0, 3, {0.0f, 50.0f, 65.0f}}, f));
  add(proto::encode(proto::RangesMsg{1, 3, {1.001f, 12.345f, 0.5f}}, f));
  add(proto::encode(proto::RangesMsg{2, 3, {49.999f, 0.001f, 20.0f}}, f));
  add(proto::encode(proto::SyncMsg{0xFFFFFFFFu, 16777215u, proto::kSyncNewEpisode}, f));
  add(proto::encode(proto::SyncMsg{7, 7000, 0}, f));
  add(proto::encode(proto::CommandMsg{7, -0.471239f, FwState::kActive}, f));
  add(proto::encode(proto::CommandMsg{8, 8.0f, FwState::kFailsafe}, f));
  add(proto::encode(proto::StatusMsg{7, FwState::kBoot, 5, 0x0001}, f));
  add(proto::encode(proto::HealthMsg{7, 2500, 0xCBF43926u}, f));
  add(proto::encode(proto::DiagMsg{7, 65535, 1, 2}, f));
  add(proto::encode(proto::FlightMsg{7, 1, proto::kPilotEscape, 412, 65535}, f));
  add(proto::encode(proto::ShieldMsg{7, proto::kShieldOverride, 3, 65535, 1000}, f));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string_view what = argc == 2 ? argv[1] : "";
  if (what == "dbc") {
    std::fputs(dbc().c_str(), stdout);
  } else if (what == "json") {
    std::puts(table().dump(2).c_str());
  } else if (what == "samples") {
    std::puts(samples().dump(2).c_str());
  } else {
    std::fprintf(stderr, "usage: arcpilot-protocol dbc|json|samples\n");
    return 2;
  }
  return 0;
}
