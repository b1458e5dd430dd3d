// temp_dir.h - a fresh folder under the system's temp directory for one test, removed after it.
#pragma once

#include <filesystem>
#include <random>
#include <string>
#include <system_error>

namespace fluid::test {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& prefix = "fluid_test_") {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / (prefix + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace fluid::test
