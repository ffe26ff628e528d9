#include <gtest/gtest.h>

#include "drivebench/core/csv_table.hpp"
#include "drivebench/core/load_profile.hpp"

using namespace drivebench::core;

namespace {
std::string error_of(std::string_view text, std::vector<std::string> req = {}) {
  try {
    parse_csv_table(text, "cycles/my.csv", std::move(req));
  } catch (const CsvError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CsvTable, ParsesHeaderCommentsAndNumbers) {
  const auto t = parse_csv_table("# a custom cycle\ntime_s, speed_kmh\n0, 0\n\n10,+50.5\n20, 1e1\n", "x.csv",
                                 {"time_s", "speed_kmh"});
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[1], "speed_kmh");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(t.rows[1][1], 50.5);
  EXPECT_DOUBLE_EQ(t.column("speed_kmh")[2], 10.0);
  EXPECT_THROW(t.column("nope"), std::out_of_range);
}

TEST(CsvTable, AcceptsSemicolonsAndCrlf) {
  const auto t = parse_csv_table("t;torque_Nm\r\n0;1\r\n1;2\r\n", "x.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.rows[1][1], 2.0);
}

TEST(CsvTable, ErrorsNameSourceLineAndReason) {
  auto e = error_of("time_s,v\n0,1\n2,3\n1,4\n");
  EXPECT_NE(e.find("cycles/my.csv:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("non-monotonic time"), std::string::npos) << e;

  e = error_of("time_s,v\n0,1\n1,abc\n");
  EXPECT_NE(e.find("cycles/my.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("non-numeric"), std::string::npos) << e;
  EXPECT_NE(e.find("'v'"), std::string::npos) << e;

  e = error_of("# only comments\ntime_s,speed\n0,1\n", {"time_s", "speed_kmh"});
  EXPECT_NE(e.find("cycles/my.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("missing required column 'speed_kmh'"), std::string::npos) << e;

  e = error_of("");
  EXPECT_NE(e.find("cycles/my.csv"), std::string::npos) << e;
  EXPECT_NE(e.find("empty file"), std::string::npos) << e;

  e = error_of("# nothing\n\n");
  EXPECT_NE(e.find("empty file"), std::string::npos) << e;

  e = error_of("t,v\n");
  EXPECT_NE(e.find("no data rows"), std::string::npos) << e;

  e = error_of("t,v\n0,1,2\n");
  EXPECT_NE(e.find(":2:"), std::string::npos) << e;

  e = error_of("t,v\n0,1\n1,inf\n");  // finite numbers only
  EXPECT_NE(e.find("non-numeric"), std::string::npos) << e;
}

TEST(LoadProfile, FromCsvTableInterpolatesAndRateLimits) {
  const auto t = parse_csv_table("time_s,torque_Nm\n0,0\n1,2\n3,2\n", "load.csv");
  auto spec = profile_from_table(t, "time_s", "torque_Nm", ProfileSpec::Kind::Ramps, 1.0, 1.0);
  Profile p(spec);
  EXPECT_DOUBLE_EQ(p.target(0.5), 1.0);
  EXPECT_DOUBLE_EQ(p.target(2.0), 2.0);
  // The same table as steps, with the 1 N m/s limit: from 0 to 2 takes 2 s after t = 1.
  spec = profile_from_table(t, "time_s", "torque_Nm", ProfileSpec::Kind::Steps, 1.0, 1.0);
  Profile s(spec);
  const double dt = 1e-3;
  double v = 0.0;
  for (int k = 0; k <= 2000; ++k) v = s.step(k * dt, dt);  // t = 2 s
  // limited: steps k = 1000..2000 (t = 1 s .. 2 s) each move 1 N m/s * 1 ms: 1001 increments
  EXPECT_NEAR(v, 1.001, 1e-9);
  EXPECT_THROW(profile_from_table(t, "time_s", "nope"), std::invalid_argument);
  EXPECT_THROW(profile_from_table(t, "time_s", "torque_Nm", ProfileSpec::Kind::Sine), std::invalid_argument);
}

TEST(LoadProfile, SineAndConstantKinds) {
  ProfileSpec s;
  s.kind = ProfileSpec::Kind::Sine;
  s.offset = 1.0;
  s.amplitude = 0.5;
  s.frequency = 2.0;
  Profile p(s);
  EXPECT_NEAR(p.target(0.125), 1.5, 1e-12);  // quarter period of 2 Hz
  EXPECT_NEAR(p.target(0.375), 0.5, 1e-12);
  ProfileSpec c;
  c.value = 1.5;
  EXPECT_DOUBLE_EQ(Profile(c).target(123.0), 1.5);
}
