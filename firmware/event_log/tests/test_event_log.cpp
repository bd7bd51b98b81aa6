// The event log's file: its schema and version checks, the runs it appends, and the writer's account of
// the events a full ring dropped (docs/event-log.md).
#include "firmware/event_log/event_log.hpp"
#include "firmware/event_log/event_recorder.hpp"
#include "firmware/event_log/event_table.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

namespace ema::firmware {
namespace {

class EventLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "event_log_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db";
    remove_files();
  }
  void TearDown() override { remove_files(); }
  void remove_files() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path_ + suffix).c_str());
  }
  /// Runs sql on the file with SQLite itself (an independent writer).
  void raw_exec(const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  std::string raw_text(const std::string& sql) {
    sqlite3* db = nullptr;
    sqlite3_open(path_.c_str(), &db);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr);
    std::string out = sqlite3_step(st) == SQLITE_ROW ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0)) : "";
    sqlite3_finalize(st);
    sqlite3_close(db);
    return out;
  }
  static std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const EventLogError& e) {
      return e.what();
    }
    return "";
  }
  std::string path_;
};

TEST_F(EventLogTest, ANewFileGetsTheSchemaVersionInWalModeAndReadsBackWhatWasWritten) {
  {
    EventLog log = EventLog::open_for_append(path_);
    EXPECT_EQ(log.run(), 1);
    EventRow r = stop_row(1'500'000'000, 5, "faulted", "driver-heartbeat at 1.5 s");
    r.figure[1] = 0.25;
    log.append(r);
  }
  EXPECT_EQ(raw_text("PRAGMA user_version"), std::to_string(kEventLogSchemaVersion));
  EXPECT_EQ(raw_text("PRAGMA journal_mode"), "wal");
  const std::vector<EventRow> rows = EventLog::open_for_reading(path_).read_all();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].seq, 1);
  EXPECT_EQ(rows[0].t_ns, 1'500'000'000);
  EXPECT_EQ(rows[0].kind, "stop");
  EXPECT_EQ(rows[0].subject, "faulted");
  EXPECT_EQ(rows[0].code, 5);
  EXPECT_FALSE(rows[0].figure[0]);  // none stays NULL
  EXPECT_EQ(rows[0].figure[1], 0.25);
}

TEST_F(EventLogTest, ASecondRunIsAppendedWithTheNextRunNumberAndSequence) {
  EventLog::open_for_append(path_).append(start_row("sim, virtual time", "first"));
  EventLog second = EventLog::open_for_append(path_);
  EXPECT_EQ(second.run(), 2);
  second.append(start_row("sim, virtual time", "second"));
  const std::vector<EventRow> rows = EventLog::open_for_reading(path_).read_all();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].seq, 2);
  EXPECT_EQ(rows[1].run, 2);
  EXPECT_EQ(rows[1].detail, "second");
}

TEST_F(EventLogTest, AnotherSchemaVersionIsRefusedNamingTheFileAndBothVersions) {
  EventLog::open_for_append(path_).append(start_row("can", ""));
  raw_exec("PRAGMA user_version = 2");
  const std::string read = error_of([this] { (void)EventLog::open_for_reading(path_); });
  EXPECT_NE(read.find(path_), std::string::npos) << read;
  EXPECT_NE(read.find("schema version 2"), std::string::npos) << read;
  EXPECT_NE(read.find("version 1 only"), std::string::npos) << read;
  EXPECT_NE(error_of([this] { (void)EventLog::open_for_append(path_); }).find("schema version 2"), std::string::npos);
}

TEST_F(EventLogTest, ADatabaseOfAnotherProgramIsRefused) {
  raw_exec("CREATE TABLE t (x)");
  const std::string e = error_of([this] { (void)EventLog::open_for_append(path_); });
  EXPECT_NE(e.find("not an event log"), std::string::npos) << e;
}

TEST_F(EventLogTest, AFileThatIsNotADatabaseIsRefusedNamed) {
  std::ofstream(path_) << "t_s,y0_m\n0.0,0.0\n";  // a CSV given by mistake
  const std::string e = error_of([this] { (void)EventLog::open_for_reading(path_); });
  EXPECT_NE(e.find(path_), std::string::npos) << e;
  EXPECT_NE(e.find("not a readable SQLite database"), std::string::npos) << e;
}

TEST_F(EventLogTest, AMissingFileIsRefusedForReadingWithTheSystemsReason) {
  const std::string e = error_of([this] { (void)EventLog::open_for_reading(path_); });
  EXPECT_NE(e.find(path_ + ": No such file or directory"), std::string::npos) << e;
}

hal::EventRecord state_event(std::int64_t t_ns) {
  hal::EventRecord e;
  e.kind = hal::EventKind::kState;
  e.t_ns = t_ns;
  e.prev_state = 2;  // idle
  e.state = 3;       // tracking
  return e;
}

TEST_F(EventLogTest, EventsAFullRingRefusedAreCountedAndLoggedWhereTheyWereLost) {
  EventLog log = EventLog::open_for_append(path_);
  EventRecorder rec(log);
  // The writer is not running: the ring takes its capacity, the 3 after it are dropped (sequence 257..259).
  const std::size_t capacity = rt::kEventRingCapacity;
  for (std::size_t k = 0; k < capacity + 3; ++k) rec.sink().record(state_event(static_cast<std::int64_t>(k)));
  rec.start();
  rec.stop();
  EXPECT_EQ(rec.written(), capacity);
  EXPECT_EQ(rec.dropped(), 3u);
  // One more after the writer restarts (sequence 260): no new gap, so no second drop row for the same 3.
  rec.start();
  rec.sink().record(state_event(1000));
  rec.stop();
  const std::vector<EventRow> rows = EventLog::open_for_reading(path_).read_all();
  ASSERT_EQ(rows.size(), capacity + 2);
  EXPECT_EQ(rows[capacity].kind, "dropped");
  EXPECT_EQ(rows[capacity].code, 3);
  EXPECT_EQ(rows[capacity + 1].kind, "state");
  EXPECT_EQ(rows[capacity + 1].t_ns, 1000);
  EXPECT_EQ(rows[0].subject, "tracking");
  EXPECT_EQ(rows[0].detail, "from idle");
  // The capacity before the restart and the one after it.
  EXPECT_NE(rec.summary_line().find(std::to_string(capacity + 1) + " events written, 3 dropped"), std::string::npos) << rec.summary_line();
}

TEST_F(EventLogTest, TheConfigurationRowHoldsTheSha256OfTheFilesBytes) {
  // FIPS 180-2, appendix B.1: SHA-256("abc").
  const std::string cfg = path_ + ".toml";
  std::ofstream(cfg) << "abc";
  const EventRow r = config_row(cfg);
  std::remove(cfg.c_str());
  EXPECT_EQ(r.subject, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(r.code, 3);  // bytes
  EXPECT_EQ(r.detail, cfg);
}

TEST_F(EventLogTest, TheTableNamesAFaultsFiguresWithTheirUnits) {
  EventRow r;
  r.kind = "fault";
  r.subject = "position-stale";
  r.figure[0] = 0.051;
  r.figure[1] = 0.05;
  EXPECT_EQ(format_figures(r), "since the last measurement [s] 0.051, timeout [s] 0.05");
}

}  // namespace
}  // namespace ema::firmware
