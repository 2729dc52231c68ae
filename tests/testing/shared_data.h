// Test helpers: where ../shared is, and how a test that needs it skips or fails.
//
// The shared data (corpus, reference streams, schemas) is found at $P25_SHARED, else at
// <repo>/../shared. When it is absent a test calling P25_REQUIRE_SHARED() is skipped with a clear
// message, except under CI (CI=true), where a missing ../shared is an error.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace p25::testing {

// Absolute path of the shared folder, or "" when it does not exist.
std::string SharedDir();
// SharedDir() + "/" + rel (no existence check).
std::string SharedPath(const std::string& rel);
// <repo>/<rel>, for assets committed in the repository (examples/, tests/data/).
std::string RepoPath(const std::string& rel);
// True when CI=true in the environment.
bool UnderCi();
// A fresh empty directory under the build tree's temp area for one test's outputs.
std::string TempDir(const std::string& name);

}  // namespace p25::testing

// Skips the current test (or fails it under CI) when ../shared is missing.
#define P25_REQUIRE_SHARED()                                                          \
  do {                                                                                \
    if (::p25::testing::SharedDir().empty()) {                                        \
      if (::p25::testing::UnderCi()) {                                                \
        FAIL() << "../shared is missing (CI=true): set P25_SHARED or lay it beside "  \
                  "the repository";                                                   \
      }                                                                               \
      GTEST_SKIP() << "../shared not found (set P25_SHARED); skipping corpus test";   \
    }                                                                                 \
  } while (0)
