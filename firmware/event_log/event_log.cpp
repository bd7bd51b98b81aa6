#include "firmware/event_log/event_log.hpp"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

namespace ema::firmware {
namespace {

// The one table (docs/event-log.md). seq is the rowid: rows are never deleted, so it runs 1, 2, ...
// without gaps; the CHECK refuses a kind this schema does not know.
constexpr const char* kSchema =
    "CREATE TABLE events ("
    " seq INTEGER PRIMARY KEY,"
    " run INTEGER NOT NULL,"
    " t_ns INTEGER NOT NULL,"
    " utc_ns INTEGER NOT NULL,"
    " kind TEXT NOT NULL CHECK (kind IN ('config','settings','start','state','fault','reset','dropped','stop')),"
    " subject TEXT NOT NULL,"
    " detail TEXT NOT NULL,"
    " state INTEGER, node INTEGER, code INTEGER,"
    " fig1 REAL, fig2 REAL, fig3 REAL)";

constexpr const char* kInsert =
    "INSERT INTO events (run, t_ns, utc_ns, kind, subject, detail, state, node, code, fig1, fig2, fig3) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)";

std::string hex_id(std::int64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%08llx", static_cast<unsigned long long>(static_cast<std::uint32_t>(v)));
  return buf;
}

void bind_optional(sqlite3_stmt* st, int i, const std::optional<std::int64_t>& v) {
  if (v) sqlite3_bind_int64(st, i, *v);
  else sqlite3_bind_null(st, i);
}

void bind_optional(sqlite3_stmt* st, int i, const std::optional<double>& v) {
  // NaN is "none" (SQLite would store it as NULL anyway).
  if (v && std::isfinite(*v)) sqlite3_bind_double(st, i, *v);
  else sqlite3_bind_null(st, i);
}

std::optional<std::int64_t> column_int(sqlite3_stmt* st, int i) {
  if (sqlite3_column_type(st, i) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_int64(st, i);
}

std::optional<double> column_real(sqlite3_stmt* st, int i) {
  if (sqlite3_column_type(st, i) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_double(st, i);
}

std::string column_text(sqlite3_stmt* st, int i) {
  const unsigned char* t = sqlite3_column_text(st, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

EventLog::EventLog(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}

EventLog::EventLog(EventLog&& o) noexcept
    : db_(std::exchange(o.db_, nullptr)), insert_(std::exchange(o.insert_, nullptr)), path_(std::move(o.path_)),
      run_(o.run_) {}

EventLog::~EventLog() {
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

void EventLog::fail(const std::string& what) const {
  throw EventLogError("event log " + path_ + ": " + what + (db_ ? std::string(": ") + sqlite3_errmsg(db_) : ""));
}

void EventLog::exec(const char* sql) {
  if (sqlite3_exec(db_, sql, nullptr, nullptr, nullptr) != SQLITE_OK) fail(std::string("cannot run ") + sql);
}

std::int64_t EventLog::query_int(const char* sql) const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK) fail("cannot read it (" + std::string(sql) + ")");
  const int rc = sqlite3_step(st);
  const std::int64_t v = rc == SQLITE_ROW ? sqlite3_column_int64(st, 0) : 0;
  sqlite3_finalize(st);
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) fail("cannot read it (" + std::string(sql) + ")");
  return v;
}

void EventLog::check_schema() const {
  const std::int64_t app = query_int("PRAGMA application_id");
  const std::int64_t version = query_int("PRAGMA user_version");
  if (app != kEventLogApplicationId)
    throw EventLogError("event log " + path_ + ": not an event log (SQLite application_id " + hex_id(app) +
                        ", an event log has " + hex_id(kEventLogApplicationId) + ")");
  if (version != kEventLogSchemaVersion)
    throw EventLogError("event log " + path_ + ": schema version " + std::to_string(version) +
                        ", this program reads and writes version " + std::to_string(kEventLogSchemaVersion) +
                        " only (docs/event-log.md)");
  if (query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'events'") != 1)
    throw EventLogError("event log " + path_ + ": no events table");
}

EventLog EventLog::open_for_append(const std::string& path) {
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  EventLog log(db, path);
  if (rc != SQLITE_OK) log.fail("cannot open or create it");
  sqlite3_busy_timeout(db, 1000);  // [ms] another process holding it briefly (a reader)
  // An empty database (new, or one whose creation was killed before its commit) gets the schema.
  if (log.query_int("SELECT count(*) FROM sqlite_master") == 0 && log.query_int("PRAGMA user_version") == 0) {
    log.exec("BEGIN IMMEDIATE");
    log.exec(kSchema);
    log.exec(("PRAGMA application_id = " + std::to_string(kEventLogApplicationId)).c_str());
    log.exec(("PRAGMA user_version = " + std::to_string(kEventLogSchemaVersion)).c_str());
    log.exec("COMMIT");
  }
  log.check_schema();
  // WAL: a commit appends to the log file and never rewrites pages in place, so a process killed at any
  // instant leaves the committed transactions and none of the uncommitted one. synchronous = FULL
  // also syncs the WAL at every commit, so they survive a power loss too (docs/event-log.md).
  log.exec("PRAGMA journal_mode = WAL");
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr) != SQLITE_OK) log.fail("cannot read journal_mode");
  const bool wal = sqlite3_step(st) == SQLITE_ROW && std::strcmp(column_text(st, 0).c_str(), "wal") == 0;
  sqlite3_finalize(st);
  if (!wal) log.fail("cannot put it in WAL journal mode");
  log.exec("PRAGMA synchronous = FULL");
  log.run_ = log.query_int("SELECT coalesce(max(run), 0) FROM events") + 1;
  if (sqlite3_prepare_v2(db, kInsert, -1, &log.insert_, nullptr) != SQLITE_OK) log.fail("cannot prepare the insert");
  return log;
}

EventLog EventLog::open_for_reading(const std::string& path) {
  struct stat sb {};
  if (::stat(path.c_str(), &sb) != 0)
    throw EventLogError("event log " + path + ": " + std::strerror(errno));
  if (!S_ISREG(sb.st_mode)) throw EventLogError("event log " + path + ": not a regular file");
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  EventLog log(db, path);
  if (rc != SQLITE_OK) log.fail("cannot open it");
  // The header is read on the first statement: a file that is not a database fails here, named.
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_master", -1, &st, nullptr) != SQLITE_OK ||
      sqlite3_step(st) != SQLITE_ROW) {
    sqlite3_finalize(st);
    log.fail("not a readable SQLite database");
  }
  sqlite3_finalize(st);
  log.check_schema();
  return log;
}

void EventLog::begin() { exec("BEGIN IMMEDIATE"); }

void EventLog::commit() { exec("COMMIT"); }

void EventLog::append(const EventRow& r) {
  sqlite3_stmt* st = insert_;
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  sqlite3_bind_int64(st, 1, run_);
  sqlite3_bind_int64(st, 2, r.t_ns);
  sqlite3_bind_int64(st, 3, r.utc_ns);
  sqlite3_bind_text(st, 4, r.kind.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 5, r.subject.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(st, 6, r.detail.c_str(), -1, SQLITE_TRANSIENT);
  bind_optional(st, 7, r.state);
  bind_optional(st, 8, r.node);
  bind_optional(st, 9, r.code);
  for (int i = 0; i < 3; ++i) bind_optional(st, 10 + i, r.figure[static_cast<unsigned>(i)]);
  if (sqlite3_step(st) != SQLITE_DONE) fail("cannot insert a " + r.kind + " event");
}

std::vector<EventRow> EventLog::read_all() const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_,
                         "SELECT seq, run, t_ns, utc_ns, kind, subject, detail, state, node, code, fig1, fig2, fig3 "
                         "FROM events ORDER BY seq",
                         -1, &st, nullptr) != SQLITE_OK)
    fail("cannot read the events");
  std::vector<EventRow> rows;
  int rc = SQLITE_ROW;
  while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
    EventRow r;
    r.seq = sqlite3_column_int64(st, 0);
    r.run = sqlite3_column_int64(st, 1);
    r.t_ns = sqlite3_column_int64(st, 2);
    r.utc_ns = sqlite3_column_int64(st, 3);
    r.kind = column_text(st, 4);
    r.subject = column_text(st, 5);
    r.detail = column_text(st, 6);
    r.state = column_int(st, 7);
    r.node = column_int(st, 8);
    r.code = column_int(st, 9);
    for (int i = 0; i < 3; ++i) r.figure[static_cast<unsigned>(i)] = column_real(st, 10 + i);
    rows.push_back(std::move(r));
  }
  sqlite3_finalize(st);
  if (rc != SQLITE_DONE) fail("cannot read the events");
  return rows;
}

}  // namespace ema::firmware
