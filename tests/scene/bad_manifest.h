#pragma once
/// tests/scenes/bad/EXPECTED.tsv, the bad-input matrix (its header documents the format),
/// read once for the loader test (scene_test) and the command-line test (bad_input_test).

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace dermis::test {

struct BadRow {
  std::string file;      ///< the shot, relative to the folder
  std::string location;  ///< JSON pointer, line:col, empty, or "<other file>:<line>"
  std::string message;   ///< a fragment of the message
  bool render = false;   ///< found by `dermis render` after a successful load
  int line = 0;          ///< line of EXPECTED.tsv, for failure messages
};

inline bool is_line_col(const std::string& s) {
  size_t colon = s.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) return false;
  for (size_t i = 0; i < s.size(); ++i)
    if (i != colon && !std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

/// Every row of `dir`/EXPECTED.tsv in file order; a malformed row is a test failure.
inline std::vector<BadRow> read_bad_manifest(const std::string& dir) {
  std::vector<BadRow> rows;
  std::ifstream in(dir + "/EXPECTED.tsv");
  EXPECT_TRUE(in) << "missing " << dir << "/EXPECTED.tsv";
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(text);
    for (std::string c; std::getline(ss, c, '\t');) cols.push_back(c);
    if (cols.size() < 3 || cols.size() > 4 || (cols.size() == 4 && cols[3] != "load" && cols[3] != "render")) {
      ADD_FAILURE() << "EXPECTED.tsv:" << n << ": expected file, location, message[, load|render]: " << text;
      continue;
    }
    rows.push_back({cols[0], cols[1], cols[2], cols.size() == 4 && cols[3] == "render", n});
  }
  return rows;
}

/// What the error of `row` prints before its message, for the shot given as `shot_path`.
inline std::string expected_prefix(const BadRow& row, const std::string& shot_path, const std::string& dir) {
  if (row.location.empty()) return shot_path + ": ";
  if (row.location[0] == '/') return shot_path + ": " + row.location + ": ";
  if (is_line_col(row.location)) return shot_path + ":" + row.location + ": ";
  return dir + "/" + row.location + ": ";
}

/// True when `printed` (one formatted error) is the error of `row`.
inline bool matches(const std::string& printed, const BadRow& row, const std::string& shot_path,
                    const std::string& dir) {
  std::string prefix = expected_prefix(row, shot_path, dir);
  return printed.rfind(prefix, 0) == 0 && printed.find(row.message, prefix.size()) != std::string::npos;
}

}  // namespace dermis::test
