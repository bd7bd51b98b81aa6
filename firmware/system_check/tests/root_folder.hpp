// A folder of real files laid out like /sys, /proc and /dev, for the checks' root parameter.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace ema::firmware::system_check::testing {

class RootFolder {
 public:
  RootFolder() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ema-system-check.XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) ADD_FAILURE() << "mkdtemp " << tmpl;
    path_ = tmpl;
  }
  ~RootFolder() { std::filesystem::remove_all(path_); }
  RootFolder(const RootFolder&) = delete;
  RootFolder& operator=(const RootFolder&) = delete;

  /// Writes text to root + rel (rel starts with '/'), creating the folders on the way.
  void write(const std::string& rel, const std::string& text) const {
    const std::filesystem::path p = path_ + rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace ema::firmware::system_check::testing
