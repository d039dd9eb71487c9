#pragma once
// The names a request may give to files it writes into a piece folder
// (uploads), and a piece's name in URLs. Reading a piece's files is
// cpp-httplib's mount (studio_server.cpp), which keeps paths inside.
#include <filesystem>
#include <string>

namespace anamorph::studio {

// A plain file name: 1..100 characters of [A-Za-z0-9._-], not starting
// with '.', e.g. "bunny.ply". Throws RequestError(400) naming the rule.
void CheckFileName(const std::string& name);

// A piece's name in URLs: its folder's name, checked like a file name.
std::string PieceName(const std::filesystem::path& folder);

}  // namespace anamorph::studio
