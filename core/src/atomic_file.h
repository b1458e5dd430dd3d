// atomic_file.h - output files are written to path.tmp and renamed, so that a crash never
// leaves a partial file under the final name. Internal to core.
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace fluid::detail {

inline std::string os_reason() { return std::strerror(errno); }

// Writes via path.tmp and renames, so a crash never leaves a partial file under the final name.
template <class Fn>
inline void write_atomically(const std::string& path, std::ios::openmode mode, Fn&& fill) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, mode | std::ios::out | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open " + tmp + " for writing: " + os_reason());
    fill(out);
    out.flush();
    if (!out) {
      const std::string why = os_reason();
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp + ": " + why);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
}

}  // namespace fluid::detail
