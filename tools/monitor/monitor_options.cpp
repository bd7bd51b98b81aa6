#include "tools/monitor/monitor_options.hpp"

#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ema::monitor {
namespace {

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "ema-monitor: %s\nrun ema-monitor --help for the options\n", what.c_str());
  std::exit(2);
}

bool is_loopback(const std::string& address) {
  in_addr a{};
  return inet_pton(AF_INET, address.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

std::string read_token(const std::string& path) {
  std::ifstream in(path);
  if (!in) usage_error("--token-file " + path + ": cannot be read");
  std::string token;
  std::getline(in, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.size() < 16 || token.size() > 200)
    usage_error("--token-file " + path + ": the token on its first line has " + std::to_string(token.size()) +
                " characters; allowed 16..200");
  for (const char c : token)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_')
      usage_error("--token-file " + path + ": the token may hold only letters, digits, '-' and '_' (it travels in a URL)");
  return token;
}

}  // namespace

std::string default_web_root() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "/usr/share/ema-monitor/www";
  const std::filesystem::path dir = exe.parent_path();
  if (std::filesystem::exists(dir / "www" / "index.html")) return (dir / "www").string();
  return (dir.parent_path() / "share" / "ema-monitor" / "www").string();
}

MonitorOptions parse_options(int argc, char** argv) {
  MonitorOptions o;
  o.web.web_root = default_web_root();
  std::string token_file;
  CLI::App app{"ema-monitor: the live view of a running ema-controller. Receives its telemetry stream\n"
               "(docs/telemetry.md) and serves one read-only page that plots it.",
               "ema-monitor"};
  app.footer("exit status: 0 stopped by SIGINT/SIGTERM, 1 a socket could not be opened, 2 usage error");
  app.add_option("--telemetry-port", o.telemetry_port, "UDP port of the controller's stream ([telemetry] port)")
      ->capture_default_str();
  app.add_option("--telemetry-bind", o.telemetry_bind, "IPv4 address the stream is received on")->capture_default_str();
  app.add_option("--http-bind", o.web.bind_address, "IPv4 address the page is served on; any other than loopback "
                                                    "needs --token-file")
      ->capture_default_str();
  app.add_option("--http-port", o.web.port, "TCP port of the page (0: the kernel chooses, printed at start)")
      ->capture_default_str();
  app.add_option("--token-file", token_file, "file whose first line is the token every request must carry as "
                                             "?token=...")
      ->type_name("FILE");
  app.add_option("--web-root", o.web.web_root, "folder of the page and the plotting library")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    std::exit(0);
  } catch (const CLI::ParseError& e) {
    usage_error(e.what());
  }
  in_addr probe{};
  if (inet_pton(AF_INET, o.web.bind_address.c_str(), &probe) != 1)
    usage_error("--http-bind " + o.web.bind_address + ": not an IPv4 address");
  if (!token_file.empty()) o.web.token = read_token(token_file);
  if (!is_loopback(o.web.bind_address) && !o.web.token)
    usage_error("--http-bind " + o.web.bind_address + " is reachable from other hosts: give --token-file FILE "
                "(a token of 16..200 letters, digits, '-' or '_'), or bind 127.0.0.1");
  if (!std::filesystem::exists(std::filesystem::path(o.web.web_root) / "index.html"))
    usage_error("--web-root " + o.web.web_root + ": no index.html there (build the ema_monitor_www target, or "
                "install the monitor)");
  return o;
}

}  // namespace ema::monitor
