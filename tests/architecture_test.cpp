// The house rules of docs/architecture.md, checked against the tree: every folder includes only
// headers of the libraries its row of the table names (and those rows lie above it, so the graph
// is acyclic), and public headers show the standard library, Eigen and our own types only. The
// checker is first run on a small made-up tree with a known violation of each kind, so that a
// checker that finds nothing cannot pass for a tree that keeps the rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace dynzone {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// One row of the table: a folder, the targets it builds and the targets it may use.
struct Row {
  std::string folder;
  std::vector<std::string> targets;
  std::vector<std::string> depends_on;
  bool anything = false;  ///< "anything" (tests, benchmarks).
};

std::vector<std::string> targets_in(const std::string& text) {
  std::vector<std::string> out;
  const std::regex target(R"(dynzone_\w+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), target); it != std::sregex_iterator(); ++it) out.push_back(it->str());
  return out;
}

/// The rows of the first table whose first cell is a `folder/`.
std::vector<Row> read_table(const std::string& markdown) {
  std::vector<Row> rows;
  std::istringstream in(markdown);
  std::string line;
  const std::regex row(R"(^\| `([a-z_]+)/` \| ([^|]*) \| ([^|]*) \|)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (!std::regex_search(line, m, row)) continue;
    rows.push_back({m[1], targets_in(m[2]), targets_in(m[3]), m[3].str().find("anything") != std::string::npos});
  }
  return rows;
}

/// Folders whose headers are generated into the build tree by lcmtypes/ (lcm-gen's packages).
const std::set<std::string> kGeneratedPackages = {"hrc", "drake", "bot_core"};

/// Every way the tree at `root` breaks the rules of `table`, one sentence each.
std::vector<std::string> violations(const fs::path& root, const std::vector<Row>& table) {
  std::vector<std::string> out;
  std::map<std::string, std::string> folder_of_target;
  std::map<std::string, size_t> first_row_of_folder;
  for (size_t i = 0; i < table.size(); ++i) {
    for (const std::string& t : table[i].targets) folder_of_target[t] = table[i].folder;
    first_row_of_folder.emplace(table[i].folder, i);
  }
  // The folders each folder may include from: its own, and those of the targets its rows name.
  std::map<std::string, std::set<std::string>> allowed;
  for (size_t i = 0; i < table.size(); ++i) {
    const Row& r = table[i];
    allowed[r.folder].insert(r.folder);
    for (const std::string& t : r.depends_on) {
      const auto f = folder_of_target.find(t);
      if (f == folder_of_target.end()) {
        out.push_back("the row of " + r.folder + "/ names " + t + ", which no row builds");
        continue;
      }
      if (first_row_of_folder.at(f->second) >= first_row_of_folder.at(r.folder) && f->second != r.folder)
        out.push_back("the row of " + r.folder + "/ names " + t + ", whose row is not above it");
      allowed[r.folder].insert(f->second);
    }
  }
  const std::regex quoted(R"(^\s*#\s*include\s+"([a-z_]+)/[^"]+")");
  const std::regex angled(R"(^\s*#\s*include\s+<([^>]+)>)");
  for (const auto& [folder, may] : allowed) {
    const size_t row = first_row_of_folder.at(folder);
    if (table[row].anything || !fs::is_directory(root / folder)) continue;
    const bool library = !table[row].targets.empty() && folder != "app" && folder != "fuzz";
    for (const fs::directory_entry& e : fs::directory_iterator(root / folder)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".hpp" && ext != ".cpp") continue;
      const std::string name = folder + "/" + e.path().filename().string();
      std::istringstream in(read_text(e.path()));
      std::string line;
      while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, quoted)) {
          const std::string to = kGeneratedPackages.count(m[1]) ? "lcmtypes" : m[1].str();
          if (!first_row_of_folder.count(to)) continue;  // not one of our libraries
          if (!may.count(to))
            out.push_back(name + " includes \"" + m[1].str() + "/...\", but the row of " + folder + "/ does not name " + to +
                          "/'s library");
        } else if (library && ext == ".hpp" && std::regex_search(line, m, angled)) {
          const std::string header = m[1];
          const bool standard = header.find('/') == std::string::npos && header.find(".h") == std::string::npos;
          const bool eigen = header.rfind("Eigen/", 0) == 0 || header.rfind("unsupported/Eigen/", 0) == 0;
          if (!standard && !eigen && name != "robot/yaml_unique_keys.hpp")
            out.push_back("the public header " + name + " includes <" + header + ">");
        }
      }
    }
  }
  return out;
}

TEST(Architecture, TheCheckerFindsEachKindOfViolationInAMadeUpTree) {
  const fs::path root =
      fs::temp_directory_path() / ("dynzone_architecture_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(root);
  for (const char* d : {"low", "high", "other"}) fs::create_directories(root / d);
  std::ofstream(root / "low/a.hpp") << "#include <vector>\n#include <Eigen/Core>\n#include \"high/b.hpp\"\n";  // includes upwards
  std::ofstream(root / "high/b.hpp") << "#include \"low/a.hpp\"\n#include <lcm/lcm.h>\n";                      // a heavy public header
  std::ofstream(root / "high/b.cpp") << "#include <lcm/lcm.h>\n#include \"hrc/event_t.hpp\"\n";                // fine in a source
  std::ofstream(root / "other/c.cpp") << "#include \"low/a.hpp\"\n";                                           // fine
  const std::string table =
      "| `low/` | `dynzone_low` | Eigen | x |\n"
      "| `lcmtypes/` | `dynzone_lcmtypes` | LCM | x |\n"
      "| `high/` | `dynzone_high` | `dynzone_low`; `dynzone_lcmtypes` (private) | x |\n"
      "| `other/` | `dynzone_other` | `dynzone_low`, `dynzone_other2` | x |\n";
  const std::vector<std::string> found = violations(root, read_table(table));
  fs::remove_all(root);
  const auto has = [&](const std::string& part) {
    return std::any_of(found.begin(), found.end(), [&](const std::string& v) { return v.find(part) != std::string::npos; });
  };
  EXPECT_TRUE(has("low/a.hpp includes \"high/"));
  EXPECT_TRUE(has("the public header high/b.hpp includes <lcm/lcm.h>"));
  EXPECT_TRUE(has("names dynzone_other2, which no row builds"));
  EXPECT_EQ(found.size(), 3u) << ::testing::PrintToString(found);

  // A row naming a library below it breaks the order, whatever the includes.
  const std::vector<std::string> order =
      violations(fs::path("/nonexistent"), read_table("| `a/` | `dynzone_a` | `dynzone_b` | x |\n| `b/` | `dynzone_b` | Eigen | x |\n"));
  ASSERT_EQ(order.size(), 1u);
  EXPECT_NE(order[0].find("whose row is not above it"), std::string::npos);
}

TEST(Architecture, TheTreeKeepsTheRulesOfItsTable) {
  const fs::path root = fs::path(DYNZONE_DATA_DIR).parent_path();
  const std::vector<Row> table = read_table(read_text(root / "docs/architecture.md"));
  // Every library folder of the tree has its row.
  std::set<std::string> in_table;
  for (const Row& r : table) in_table.insert(r.folder);
  for (const char* f : {"core", "robot", "safety", "lcmtypes", "perception", "bridge", "telemetry", "session", "sim", "calibration",
                        "render", "app", "fuzz", "tests", "bench"})
    EXPECT_TRUE(in_table.count(f)) << "docs/architecture.md has no row for " << f << "/";
  for (const fs::directory_entry& e : fs::directory_iterator(root)) {
    if (!e.is_directory() || !fs::exists(e.path() / "CMakeLists.txt")) continue;
    EXPECT_TRUE(in_table.count(e.path().filename().string())) << e.path().filename() << "/ is built but has no row in docs/architecture.md";
  }
  const std::vector<std::string> found = violations(root, table);
  EXPECT_TRUE(found.empty()) << ::testing::PrintToString(found);
}

}  // namespace
}  // namespace dynzone
