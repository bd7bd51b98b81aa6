// The soak's CSV check against logs the run log's own writer (firmware/csv_log.hpp) wrote: a whole one
// passes; a torn last row, a missing row, a field that is not a number and a NaN outside the injected
// cycles are each named.
#include "firmware/csv_log.hpp"
#include "tools/soak/csv_check.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <unistd.h>

namespace ema::soak {
namespace {

class CsvCheckTest : public ::testing::Test {
 protected:
  std::string path = (std::filesystem::temp_directory_path() /
                      ("soak-csv-" + std::to_string(::getpid()) + "-" +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv"))
                         .string();
  CycleRanges none;

  void TearDown() override { std::filesystem::remove(path); }

  /// Three cycles of one axis and two coils, 1 ms apart; row `nan_row` has a NaN u.
  void write(int nan_row = -1) {
    firmware::CsvLog log(path, 1, 2);
    for (int k = 0; k < 3; ++k) {
      firmware::LogRow r;
      r.record.t_ns = k * 1'000'000;
      r.truth = firmware::PlantTruth{};
      if (k == nan_row) r.record.u_tpm[0] = std::numeric_limits<double>::quiet_NaN();
      log.write(r);
    }
    log.close();
  }
  std::string text() const {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void replace_with(const std::string& t) const { std::ofstream(path, std::ios::trunc) << t; }
  std::optional<Violation> check(std::int64_t rows = 3) const {
    CsvExpectation e;
    e.rows = rows;
    e.axes = 1;
    e.coils = 2;
    e.vhat_exempt = &none;
    e.uraw_exempt = &none;
    return check_csv(path, e);
  }
};

TEST_F(CsvCheckTest, WholeLogPasses) {
  write();
  EXPECT_FALSE(check().has_value());
}

TEST_F(CsvCheckTest, TornLastRowIsNamed) {
  write();
  const std::string t = text();
  replace_with(t.substr(0, t.size() - 5));  // the writer died within the last row
  const auto v = check();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->invariant, "csv");
  EXPECT_EQ(v->cycle, 2);
}

TEST_F(CsvCheckTest, RowCountOtherThanTheCyclesIsNamed) {
  write();
  const auto v = check(4);
  ASSERT_TRUE(v.has_value());
  EXPECT_NE(v->what.find("3 rows, expected 4"), std::string::npos);
}

TEST_F(CsvCheckTest, FieldThatIsNotANumberIsNamed) {
  write();
  std::string t = text();
  t.replace(t.rfind("\n0.002000") + 1, 8, "0.00x000");
  replace_with(t);
  const auto v = check();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->cycle, 2);
  EXPECT_NE(v->what.find("not a number"), std::string::npos);
}

TEST_F(CsvCheckTest, NanOutsideTheInjectedCyclesIsNamed) {
  write(1);
  const auto v = check();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->cycle, 1);
}

}  // namespace
}  // namespace ema::soak
