#pragma once
// Atomic file output: write to a temporary file in the same folder, fsync it, rename it over the
// target, fsync the folder. A reader sees either the old file or the complete new one, never half.
#include <filesystem>
#include <string>
#include <string_view>

namespace graspcue {

// Throws RunFailure("cannot write PATH: reason") on any I/O error (full disk, permissions, ...);
// the temporary file is removed and the target is left untouched.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes);

// Validates up front that `path` can be written (its folder exists and is writable, it is not a
// folder itself). Throws BadInput naming `flag` and the path, so bad outputs fail before any work.
void check_output_path(const std::filesystem::path& path, std::string_view flag);

// Creates a folder (and parents); throws RunFailure naming it if that fails.
void make_dirs(const std::filesystem::path& dir);

// Reads a whole file; throws BadInput("FLAG: cannot read PATH: reason").
std::string read_file(const std::filesystem::path& path, std::string_view flag);

// fsyncs a folder so that a rename inside it is durable.
void fsync_dir(const std::filesystem::path& dir);

}  // namespace graspcue
