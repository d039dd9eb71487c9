#pragma once
// File names and paths a request may name inside a piece folder. Requests
// never reach outside the folder: no absolute paths, no "..", no hidden
// files, no symbolic link that leads out.
#include <filesystem>
#include <string>

namespace anamorph::studio {

// A plain file name: 1..100 characters of [A-Za-z0-9._-], not starting
// with '.', e.g. "bunny.ply". Throws RequestError(400) naming the rule.
void CheckFileName(const std::string& name);

// `relative` (e.g. "fab/report.html") resolved inside `root` (a piece or the
// web folder); throws
// RequestError 400 for a path that tries to leave the folder, 404 when
// there is no such regular file.
std::filesystem::path ResolveInside(const std::filesystem::path& root, const std::string& relative);

// A piece's name in URLs: its folder's name, checked like a file name.
std::string PieceName(const std::filesystem::path& folder);

}  // namespace anamorph::studio
