#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace real::tool {

/// Throws real::Error naming `flag` when `dir` is the root, a system folder (/usr, /etc,
/// /proc, ... and anything under them) or a folder that holds other people's folders (/home,
/// /tmp, /mnt, ..., the home folder itself): real-explore writes only into a folder of its own,
/// and --force does not change that.
void refuseSystemFolder(const std::string& flag, const std::filesystem::path& dir);

/// What `dir` holds, for a message: up to `max` names, sorted ("a, b and 3 more").
std::string describeContents(const std::filesystem::path& dir, std::size_t max = 5);

/// Checks now, before any work, that `dir` can be written: an existing folder by creating and
/// removing a file in it, a missing one by creating and removing the first missing folder of its
/// path. Throws real::Error naming `flag`, the folder and the reason (the system's message).
void requireWritable(const std::string& flag, const std::filesystem::path& dir);

/// Writes `file` under a temporary name (`file` + ".partial") and renames it into place once
/// `write` has written it, so that a writer killed half-way never leaves a file under the final
/// name. On failure the temporary file is removed and the error (real::Error) rethrown.
void writeAtomically(const std::filesystem::path& file, const std::function<void(const std::filesystem::path&)>& write);
/// writeAtomically() of a text.
void writeTextAtomically(const std::filesystem::path& file, const std::string& text);

/// The whole text of `file`, nullopt when it cannot be read.
std::optional<std::string> readText(const std::filesystem::path& file);

}  // namespace real::tool
