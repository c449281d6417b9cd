// Write-to-temp-then-rename, so an interrupted run never leaves a half-written file under the real name.
#pragma once
#include <functional>
#include <string>

namespace procspace {

// Calls write(tmp_path) then renames tmp_path to path; removes the temp file if write throws.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);
// Writes bytes to path atomically. Throws IoError.
void write_file_atomically(const std::string& path, const std::string& bytes);
std::string read_file(const std::string& path);  // throws IoError
// Same for a directory: build into a temp sibling, then swap it in (the old one is removed after the rename).
void write_directory_atomically(const std::string& dir,
                                const std::function<void(const std::string& tmp_dir)>& write);

}  // namespace procspace
