#include "tools/monitor/web_server.hpp"

#include <civetweb.h>

#include <algorithm>
#include <cstring>

namespace ema::monitor {
namespace {

WebServer* self(void* cbdata) { return static_cast<WebServer*>(cbdata); }

int begin_request(mg_connection* conn) {
  auto* s = static_cast<WebServer*>(mg_get_user_data(mg_get_context(conn)));
  if (s->authorised(conn)) return 0;  // civetweb handles it
  mg_send_http_error(conn, 403, "ema-monitor: this page needs ?token=... (the monitor's --token-file)");
  return 403;
}

int ws_connect(const mg_connection* conn, void* cbdata) { return self(cbdata)->authorised(conn) ? 0 : 1; }
void ws_ready(mg_connection* conn, void* cbdata) { self(cbdata)->on_ready(conn); }
int ws_data(mg_connection*, int flags, char*, size_t, void* cbdata) {
  // Close frames end the connection; anything else a page sends is ignored: the page commands nothing.
  if ((flags & 0x0F) == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  self(cbdata)->on_message();
  return 1;
}
void ws_close(const mg_connection* conn, void* cbdata) { self(cbdata)->on_close(conn); }

int status_handler(mg_connection* conn, void* cbdata) {
  const std::string body = self(cbdata)->status();
  mg_printf(conn,
            "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nCache-Control: no-store\r\nContent-Length: %zu\r\n"
            "Connection: close\r\n\r\n",
            body.size());
  mg_write(conn, body.data(), body.size());
  return 200;
}

}  // namespace

WebServer::CreateResult WebServer::create(const WebOptions& options) {
  std::unique_ptr<WebServer> s(new WebServer(options));
  const std::string ports = options.bind_address + ":" + std::to_string(options.port);
  const char* opts[] = {"document_root", s->options_.web_root.c_str(), "listening_ports", ports.c_str(),
                        "enable_directory_listing", "no", "num_threads", "8", "websocket_timeout_ms", "3600000",
                        "static_file_cache_control", "no-cache", nullptr};
  mg_callbacks cb{};
  cb.begin_request = begin_request;
  s->ctx_ = mg_start(&cb, s.get(), opts);
  if (s->ctx_ == nullptr)
    return {nullptr, "cannot serve the page on " + ports + " (address not local, or port in use)"};
  mg_server_port sp[1]{};
  if (mg_get_server_ports(s->ctx_, 1, sp) > 0) s->port_ = static_cast<std::uint16_t>(sp[0].port);
  mg_set_websocket_handler(s->ctx_, "/stream", ws_connect, ws_ready, ws_data, ws_close, s.get());
  mg_set_request_handler(s->ctx_, "/status.json", status_handler, s.get());
  return {std::move(s), {}};
}

WebServer::~WebServer() {
  if (ctx_) mg_stop(ctx_);
}

bool WebServer::authorised(const mg_connection* conn) const {
  if (!options_.token) return true;
  const mg_request_info* ri = mg_get_request_info(conn);
  if (ri == nullptr || ri->query_string == nullptr) return false;
  char given[256];
  const int n = mg_get_var(ri->query_string, std::strlen(ri->query_string), "token", given, sizeof given);
  if (n < 0 || static_cast<std::size_t>(n) != options_.token->size()) return false;
  // Compared in full whatever differs first, so the time taken says nothing about the token.
  unsigned char diff = 0;
  for (std::size_t i = 0; i < options_.token->size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ (*options_.token)[i]);
  return diff == 0;
}

void WebServer::on_ready(mg_connection* conn) {
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.push_back(conn);
}

void WebServer::on_close(const mg_connection* conn) {
  std::lock_guard<std::mutex> lock(mutex_);
  clients_.erase(std::remove(clients_.begin(), clients_.end(), conn), clients_.end());
}

void WebServer::broadcast(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (mg_connection* c : clients_) mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, text.data(), text.size());
}

void WebServer::set_status(std::string json) {
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(json);
}

std::string WebServer::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

unsigned WebServer::clients() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<unsigned>(clients_.size());
}

}  // namespace ema::monitor
