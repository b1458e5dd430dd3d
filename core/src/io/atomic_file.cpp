// atomic_file.cpp - write to .NAME.tmp, flush, sync, rename (atomic_file.h).
#include "fluid/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#if !defined(_WIN32)
#include <fcntl.h>
#include <unistd.h>
#endif

namespace fluid {

namespace fs = std::filesystem;

namespace {

std::string os_reason() { return std::strerror(errno); }

void remove_quietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

// The data on the disk before the rename makes them visible under the final name.
void sync_file(const std::string& path) {
#if !defined(_WIN32)
  const int fd = ::open(path.c_str(), O_RDWR);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " to sync it: " + os_reason());
  int rc;
  do rc = ::fsync(fd);
  while (rc != 0 && errno == EINTR);
  const std::string why = rc != 0 ? os_reason() : std::string();
  ::close(fd);
  if (rc != 0) throw std::runtime_error("cannot sync " + path + ": " + why);
#else
  (void)path;  // Windows: the rename replaces the file; no sync (atomic_file.h)
#endif
}

}  // namespace

std::string temp_path_for(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / ("." + p.filename().string() + ".tmp")).string();
}

bool is_temp_name(std::string_view name) {
  return name.size() > 5 && name.front() == '.' && name.substr(name.size() - 4) == ".tmp";
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& writer) {
  const std::string tmp = temp_path_for(path);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::out | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write " + path + ": cannot open " + tmp + ": " + os_reason());
      writer(out);
      out.flush();
      if (!out) throw std::runtime_error("cannot write " + path + " (through " + tmp + "): " + os_reason());
      out.close();
      if (!out) throw std::runtime_error("cannot write " + path + ": cannot close " + tmp + ": " + os_reason());
    }
    sync_file(tmp);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    remove_quietly(tmp);
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  write_file_atomically(
      path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace fluid
