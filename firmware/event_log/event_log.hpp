// The event log's file: an SQLite database with one table, events (schema, kinds and figures:
// docs/event-log.md). Written in WAL mode with synchronous = FULL, one transaction per batch, so a killed
// process or a lost power leaves every committed event whole and nothing half-written.
//
// Calling context: start-up, the event log's writer thread and exit; never the real-time thread (SQLite
// allocates and writes files).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace ema::firmware {

/// The schema this program writes and reads (PRAGMA user_version).
inline constexpr int kEventLogSchemaVersion = 1;
/// PRAGMA application_id of an event log: "EMAE".
inline constexpr std::int32_t kEventLogApplicationId = 0x454D4145;

/// A file that cannot be opened, read or written as an event log; the message names the file and why.
class EventLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row of the events table, as stored (docs/event-log.md). Optional columns are NULL when empty.
struct EventRow {
  std::int64_t seq = 0;     ///< 1, 2, ... in the order written, over every run of the file
  std::int64_t run = 0;     ///< 1 for the file's first run, then one more for each run appended
  std::int64_t t_ns = 0;    ///< [ns] loop time
  std::int64_t utc_ns = 0;  ///< [ns] CLOCK_REALTIME (UTC) when it was recorded
  std::string kind;         ///< config, settings, start, state, fault, reset, dropped, stop
  std::string subject;
  std::string detail;
  std::optional<std::int64_t> state, node, code;
  std::array<std::optional<double>, 3> figure;
};

/// The kinds a file of this schema holds, in the order docs/event-log.md lists them.
inline constexpr std::array<const char*, 8> kEventKinds = {"config", "settings", "start", "state",
                                                          "fault",  "reset",    "dropped", "stop"};

class EventLog {
 public:
  /// Opens path to append a run: creates the file with the schema when it does not exist (or is an empty
  /// database), else checks that it is an event log of this schema version. Throws EventLogError naming
  /// the path and what is wrong (another version, not an event log, not a database, cannot be created).
  static EventLog open_for_append(const std::string& path);
  /// Opens an existing event log read-only; throws EventLogError when it is missing, not an SQLite
  /// database, corrupt, not an event log, or of another schema version.
  static EventLog open_for_reading(const std::string& path);

  EventLog(EventLog&& other) noexcept;
  EventLog& operator=(EventLog&&) = delete;
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;
  ~EventLog();

  /// Starts a transaction (one per batch of events); commit() makes the batch durable. Throw EventLogError.
  void begin();
  void commit();
  /// Inserts row in the run this log appends (row.seq and row.run are assigned here). Inside begin() and
  /// commit(), or on its own as one transaction. Throws EventLogError.
  void append(const EventRow& row);

  /// Every row, in seq order. Throws EventLogError.
  std::vector<EventRow> read_all() const;

  const std::string& path() const { return path_; }
  /// The run this log appends (open_for_append), 0 when opened for reading.
  std::int64_t run() const { return run_; }

 private:
  EventLog(sqlite3* db, std::string path);
  [[noreturn]] void fail(const std::string& what) const;
  void exec(const char* sql);
  std::int64_t query_int(const char* sql) const;
  void check_schema() const;

  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::string path_;
  std::int64_t run_ = 0;
};

}  // namespace ema::firmware
