// ema-monitor's web side (civetweb): the page and its files from one folder, the stream over a WebSocket
// at /stream, the monitor's counters at /status.json. Read-only: no handler takes a command, WebSocket
// messages from a page are counted and ignored, and civetweb serves no PUT or DELETE without an
// authorisation file, which is never configured.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct mg_context;
struct mg_connection;

namespace ema::monitor {

struct WebOptions {
  std::string bind_address = "127.0.0.1";  ///< IPv4 address the page is served on
  std::uint16_t port = 8080;
  std::string web_root;                    ///< the page, its script and the plotting library
  std::optional<std::string> token;        ///< required as ?token=... on every request when set
};

class WebServer {
 public:
  struct CreateResult {
    std::unique_ptr<WebServer> server;
    std::string error;
  };
  /// Starts serving; the error names the address and port civetweb could not take.
  static CreateResult create(const WebOptions& options);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  /// Sends text to every connected page.
  void broadcast(const std::string& text);
  /// Replaces what /status.json answers.
  void set_status(std::string json);
  unsigned clients() const;
  /// The port actually bound (the one asked for, or the kernel's choice for port 0).
  std::uint16_t port() const { return port_; }

  // civetweb's callbacks (C linkage shims call these).
  bool authorised(const mg_connection* conn) const;
  void on_ready(mg_connection* conn);
  void on_close(const mg_connection* conn);
  void on_message() { messages_ignored_.fetch_add(1, std::memory_order_relaxed); }
  std::string status() const;

 private:
  explicit WebServer(WebOptions options) : options_(std::move(options)) {}

  WebOptions options_;
  mg_context* ctx_ = nullptr;
  std::uint16_t port_ = 0;
  mutable std::mutex mutex_;
  std::vector<mg_connection*> clients_;
  std::string status_ = "{}";
  std::atomic<std::uint64_t> messages_ignored_{0};
};

}  // namespace ema::monitor
