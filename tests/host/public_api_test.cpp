// libgridlight's public headers (include/gridlight) are its boundary: they
// include only each other and the C++ standard library, so no OpenCL or JSON
// type reaches a client. (tests/CMakeLists.txt also compiles each header on
// include/ alone.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

namespace fs = std::filesystem;

TEST(PublicApi, HeadersIncludeOnlyEachOtherAndTheStandardLibrary) {
  const fs::path dir = fs::path(GRIDLIGHT_SOURCE_DIR) / "include" / "gridlight";
  const std::regex include_line(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  size_t headers = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".h") continue;
    ++headers;
    std::ifstream in(entry.path());
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      std::smatch m;
      if (!std::regex_search(line, m, include_line)) continue;
      const std::string kind = m[1], name = m[2];
      const bool ours = kind == "\"" && name.rfind("gridlight/", 0) == 0 && name.find("..") == std::string::npos;
      const bool standard = kind == "<" && name.find('/') == std::string::npos && name.find('.') == std::string::npos;
      EXPECT_TRUE(ours || standard) << entry.path().filename().string() << ":" << lineno << " includes " << name;
    }
  }
  EXPECT_GE(headers, 10u);
}

TEST(PublicApi, NothingBelowTheCliReadsTheEnvironment) {
  // The CLI parses GRIDLIGHT_* into typed options; the library takes only those.
  size_t files = 0;
  for (const char* layer : {"host", "io", "include", "server"})
    for (const auto& entry : fs::recursive_directory_iterator(fs::path(GRIDLIGHT_SOURCE_DIR) / layer)) {
      if (!entry.is_regular_file()) continue;
      ++files;
      std::ifstream in(entry.path());
      std::string line;
      int lineno = 0;
      while (std::getline(in, line)) {
        ++lineno;
        EXPECT_EQ(line.find("getenv"), std::string::npos) << entry.path().string() << ":" << lineno << ": " << line;
      }
    }
  EXPECT_GT(files, 20u);
}
