// The rows of conformance/suite.tsv (docs/conformance.md), for the conformance tests.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/testing/shared_data.h"

namespace p25 {

struct Row {
  std::string file, md5, source, flags, what;
};

inline std::vector<Row> LoadSuite() {
  std::vector<Row> rows;
  std::ifstream in(testing::RepoPath("conformance/suite.tsv"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) f.push_back(cell);
    if (f.size() == 5) rows.push_back({f[0], f[1], f[2], f[3], f[4]});
  }
  return rows;
}

// The stream's path: a repository file, or "shared:..." under ../shared ("" without it).
inline std::string RowPath(const Row& r) {
  if (r.file.rfind("shared:", 0) == 0) {
    if (testing::SharedDir().empty()) return "";
    return testing::SharedPath(r.file.substr(7));
  }
  return testing::RepoPath("conformance/" + r.file);
}

}  // namespace p25
