// Reading files a test wrote (or the program under test wrote) back as text.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace omnimapper::testing {

/// The whole file as bytes (binary mode: "\r\n" stays as written); "" when it
/// cannot be opened, so a missing file fails the test's comparison, not the run.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `text` split at '\n' (the newline dropped, a final newline gives no empty line).
inline std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// The lines of the file at `p` (see linesOf); empty when it cannot be opened.
inline std::vector<std::string> fileLines(const std::filesystem::path& p) {
  return linesOf(slurp(p));
}

}  // namespace omnimapper::testing
