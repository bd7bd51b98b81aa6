// Small readers of the kernel's text files (/sys, /proc) for the pre-flight. Every path is taken below a
// root folder: "" on the board, a folder the tests build elsewhere.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace ema::firmware::system_check {

/// The first line of root + path without its newline; nullopt when the file cannot be read.
std::optional<std::string> read_first_line(const std::string& root, const std::string& path);

/// The value of "Key:\tvalue" in a /proc/<pid>/status style file, nullopt when absent.
std::optional<std::string> status_field(const std::string& root, const std::string& path, const std::string& key);

/// A kernel CPU list ("0-3,8,10-11"; "" is the empty list) as sorted CPU numbers; nullopt when malformed.
std::optional<std::vector<int>> parse_cpu_list(const std::string& text);

/// The inverse of parse_cpu_list: "0-3,8"; "none" for the empty list.
std::string format_cpu_list(const std::vector<int>& cpus);

}  // namespace ema::firmware::system_check
