// atomic_file.h - every file a run writes goes through here: written whole to a temporary name
// in the same folder, flushed to the disk, and only then renamed over the final name, so that a
// run killed at any moment (SIGKILL, a crash, a lost machine) leaves each file either as it was
// before or complete, never half-written under its final name.
//
//   write_file_atomically("out/run/summary.json", [&](std::ostream& out) { out << text; });
//
// The temporary file is `.NAME.tmp` beside `NAME` (hidden, and ending in .tmp, so no reader
// globbing for `*.ply`, `*.vtp` or `*.pvd` takes it for an output); a run that starts in the folder
// removes such leftovers. On POSIX the data are fsync'ed before the rename (after a power loss
// the name holds the old or the new content, not an empty file); the rename itself is atomic
// there (rename(2)); on Windows std::filesystem::rename replaces the file (MoveFileEx) without
// that guarantee against a power loss.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace fluid {

// `.NAME.tmp` in the folder of `path` (NAME its file name).
std::string temp_path_for(const std::string& path);
// Whether a file name (no folder) is one temp_path_for gives: starts with '.' and ends ".tmp".
bool is_temp_name(std::string_view file_name);

// Writes `writer`'s output to temp_path_for(path), flushes and syncs it, and renames it to
// `path`. Throws std::runtime_error naming the file and the OS's reason when it cannot open,
// write, sync or rename (the temporary file is removed then), and lets the writer's own
// exceptions through (also removing it). The stream is binary: "\n" stays "\n" on Windows too.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& writer);
// The same for bytes already in memory.
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace fluid
