// The shipped DBC is exactly what the code's table generates, and standard
// tooling (python3-canmatrix) reads it with the same fields and values.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct RunResult {
  int status = -1;
  std::string out;
};

RunResult run(const std::string& cmd) {
  RunResult r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  r.status = ::pclose(p);
  return r;
}

}  // namespace

TEST(ProtocolDbc, ShippedFileEqualsTheGeneratedOne) {
  const RunResult gen = run(std::string("'") + ARCPILOT_PROTOCOL_TOOL + "' dbc");
  ASSERT_EQ(gen.status, 0);
  std::ifstream in(ARCPILOT_DBC_FILE, std::ios::binary);
  ASSERT_TRUE(in) << ARCPILOT_DBC_FILE;
  std::stringstream shipped;
  shipped << in.rdbuf();
  EXPECT_EQ(shipped.str(), gen.out) << "regenerate: arcpilot-protocol dbc > firmware/protocol/arcpilot.dbc";
}

TEST(ProtocolDbc, CanmatrixLoadsItAndAgreesFieldByField) {
  const RunResult check = run(std::string("'") + ARCPILOT_PYTHON + "' '" + ARCPILOT_CHECK_DBC + "' '" +
                              ARCPILOT_PROTOCOL_TOOL + "' '" + ARCPILOT_DBC_FILE + "' 2>&1");
  EXPECT_EQ(check.status, 0) << check.out;
  EXPECT_NE(check.out.find("checked 12 messages, 45 signals, 16 sample frames: 0 mismatches"), std::string::npos)
      << check.out;
}
