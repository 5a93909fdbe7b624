#pragma once
// Inputs that are several files (fuzz_world): the text up to the first marker line is the main
// file, and each line "#@file <relative path>" starts another file, written under the target's
// own folder. Paths with "..", absolute paths and unusual characters are skipped, so a fuzz
// input never writes outside that folder.

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace real::fuzz {

constexpr const char* kFileMarker = "#@file ";

struct InputFile {
  std::string path;  ///< relative to the folder
  std::string content;
};

/// The files of `text`: the first is `main` (the text before any marker), the rest as marked.
inline std::vector<InputFile> splitFiles(const std::string& text, const std::string& main) {
  std::vector<InputFile> files{{main, {}}};
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (line.rfind(kFileMarker, 0) == 0) {
      files.push_back({line.substr(std::string(kFileMarker).size()), {}});
    } else {
      files.back().content += line;
      if (end != std::string::npos) files.back().content += '\n';
    }
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return files;
}

inline bool safePath(const std::string& path) {
  if (path.empty() || path.size() > 80 || path[0] == '/' || path.find("..") != std::string::npos) return false;
  for (const char c : path) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == '/';
    if (!ok) return false;
  }
  return true;
}

/// A folder of this process's own under the temporary directory, emptied.
inline std::filesystem::path freshFolder(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("real_fuzz_" + name + "_" + std::to_string(getpid()));
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes the safe ones of `files` (at most `max_files`) under `dir`.
inline void writeFiles(const std::filesystem::path& dir, const std::vector<InputFile>& files, std::size_t max_files = 12) {
  for (std::size_t i = 0; i < files.size() && i < max_files; ++i) {
    if (!safePath(files[i].path)) continue;
    const std::filesystem::path file = dir / files[i].path;
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec || std::filesystem::is_directory(file, ec)) continue;
    std::ofstream(file, std::ios::binary) << files[i].content;
  }
}

}  // namespace real::fuzz
