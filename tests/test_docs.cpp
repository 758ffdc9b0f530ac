// The README and docs/ say what is so: every YAML snippet is lines of a file of the repository
// (named by a `<!-- snippet: PATH -->` line above it), the example scenarios the snippets come
// from load and fly to their documented outcomes, and the counts and lists that can be derived
// from the tree (the malformed corpus, the library's layers, setup's packages, the shipped
// scenarios) are the tree's. No user-facing text labels a figure with a work period.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/scenario/scenario.hpp"
namespace test_docs {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const fs::path kSource = MORPHEUS_SOURCE_DIR;
const std::string kSim = MORPHEUS_SIM_EXE;

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (b <= text.size()) {
    const std::size_t e = text.find('\n', b);
    if (e == std::string::npos) {
      if (b < text.size()) out.push_back(text.substr(b));
      break;
    }
    out.push_back(text.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

// README.md and every docs/*.md, by path relative to the repository.
std::vector<std::string> userDocs() {
  std::vector<std::string> docs = {"README.md"};
  for (const fs::directory_entry& e : fs::directory_iterator(kSource / "docs")) {
    if (e.path().extension() == ".md") docs.push_back("docs/" + e.path().filename().string());
  }
  std::sort(docs.begin(), docs.end());
  return docs;
}

struct Snippet {
  std::string doc;   // the document
  int line = 0;      // its ```yaml line (1-based)
  std::string file;  // the snippet line's PATH, "" when there is none
  std::vector<std::string> body;
};

std::vector<Snippet> yamlSnippets(const std::string& doc) {
  const std::vector<std::string> lines = splitLines(readFile(kSource / doc));
  const std::regex marker(R"(^<!-- snippet: (\S+) -->$)");
  std::vector<Snippet> out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] != "```yaml") continue;
    Snippet s;
    s.doc = doc;
    s.line = static_cast<int>(i + 1);
    std::smatch m;
    if (i > 0 && std::regex_match(lines[i - 1], m, marker)) s.file = m[1];
    for (++i; i < lines.size() && lines[i] != "```"; ++i) s.body.push_back(lines[i]);
    out.push_back(s);
  }
  return out;
}

// True when `body` is a contiguous run of the lines of `file`.
bool isExcerpt(const std::vector<std::string>& body, const std::vector<std::string>& file) {
  if (body.empty()) return false;
  for (std::size_t i = 0; i + body.size() <= file.size(); ++i) {
    if (std::equal(body.begin(), body.end(), file.begin() + static_cast<long>(i))) return true;
  }
  return false;
}

}  // namespace

// Every ```yaml block of the README and docs/ is lines of the file named above it, so a snippet
// cannot drift from what runs (the shipped flights are flown by the batch baseline test and
// test_flights.cpp; the examples below).
TEST(DocsSnippets, EveryYamlBlockIsLinesOfItsFile) {
  int n = 0;
  for (const std::string& doc : userDocs()) {
    for (const Snippet& s : yamlSnippets(doc)) {
      ++n;
      SCOPED_TRACE(s.doc + ":" + std::to_string(s.line));
      ASSERT_FALSE(s.file.empty()) << "a ```yaml block without a `<!-- snippet: PATH -->` line above it";
      const fs::path file = kSource / s.file;
      ASSERT_TRUE(fs::is_regular_file(file)) << s.file << " does not exist";
      EXPECT_TRUE(isExcerpt(s.body, splitLines(readFile(file))))
          << "the snippet is not a run of lines of " << s.file << ": copy them from the file";
    }
  }
  EXPECT_GE(n, 6) << "the README's and docs' YAML snippets were not found";
}

// Every snippet's file is a scenario that loads (the sweep's points included, through batch's own
// validation in the runs below).
TEST(DocsSnippets, SnippetFilesLoad) {
  std::set<std::string> files;
  for (const std::string& doc : userDocs()) {
    for (const Snippet& s : yamlSnippets(doc)) files.insert(s.file);
  }
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    EXPECT_NO_THROW(morpheus::loadScenario((kSource / f).string()));
  }
}

// scenarios/examples/hover_sweep.yaml, the README's sweep: 16 runs, every one passing (exit 0).
TEST(DocsSnippets, HoverSweepRunsAsDocumented) {
  TempDir tmp;
  const CliResult r = runCommand(kSim, {"batch", (kSource / "scenarios/examples/hover_sweep.yaml").string(), "--jobs", "2",
                                        "--out", (tmp.path() / "b").string()},
                                 tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, ": 16 runs, 16 passed")) << r.output;
}

// scenarios/examples/faults_tour.yaml, the faults snippet: flown to its expectations (exit 0).
TEST(DocsSnippets, FaultsTourFliesAsDocumented) {
  TempDir tmp;
  const CliResult r = runCommand(kSim, {(kSource / "scenarios/examples/faults_tour.yaml").string(), "--quiet", "--out",
                                        (tmp.path() / "o").string()},
                                 tmp);
  EXPECT_EQ(r.code, 0) << r.output;
}

// docs/testing.md's corpus counts are the corpus's.
TEST(DocsCounts, TestingMdCorpusCounts) {
  auto count = [](const fs::path& dir) {
    int n = 0;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) n += e.path().extension() == ".yaml" ? 1 : 0;
    return n;
  };
  const fs::path corpus = kSource / "tests/malformed";
  const std::string text = readFile(kSource / "docs/testing.md");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(\((\d+) scenarios and (\d+) vehicle\s+files)")));
  EXPECT_EQ(std::stoi(m[1]), count(corpus)) << "docs/testing.md: the number of tests/malformed/*.yaml";
  EXPECT_EQ(std::stoi(m[2]), count(corpus / "vehicles")) << "docs/testing.md: the number of tests/malformed/vehicles/*.yaml";
  ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(`tests/malformed/world/` \((\d+) files)")));
  EXPECT_EQ(std::stoi(m[1]), count(corpus / "world")) << "docs/testing.md: the number of tests/malformed/world/*.yaml";
}

// The run counts quoted for `batch scenarios/` are the number of shipped scenarios.
TEST(DocsCounts, BatchScenariosRunCount) {
  int shipped = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(kSource / "scenarios")) {
    shipped += e.is_regular_file() && e.path().extension() == ".yaml" ? 1 : 0;
  }
  int quoted = 0;
  for (const std::string& doc : userDocs()) {
    const std::string text = readFile(kSource / doc);
    const std::regex re(R"(`(?:batch )?scenarios/` \((\d+) runs)");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) {
      ++quoted;
      EXPECT_EQ(std::stoi((*it)[1]), shipped) << doc << ": " << it->str();
    }
  }
  EXPECT_GE(quoted, 1) << "docs/cluster.md quotes the run count of `batch scenarios/`";
}

// The README's Layout table has a row per folder of lib/morpheus with tests/check_layers.py's layer.
TEST(DocsCounts, LayoutTableIsTheLayers) {
  const std::string layers = readFile(kSource / "tests/check_layers.py");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(layers, m, std::regex(R"(LAYER = \{([^}]*)\})")));
  const std::string table = m[1];
  std::map<std::string, int> layer;
  const std::regex entry(R"#("([a-z_]+)": (\d+))#");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), entry); it != std::sregex_iterator(); ++it) {
    layer[(*it)[1]] = std::stoi((*it)[2]);
  }
  const std::string readme = readFile(kSource / "README.md");
  for (const fs::directory_entry& e : fs::directory_iterator(kSource / "lib/morpheus")) {
    if (!e.is_directory()) continue;
    const std::string folder = e.path().filename().string();
    SCOPED_TRACE(folder);
    ASSERT_TRUE(layer.count(folder)) << "not in tests/check_layers.py";
    const std::regex row("\\| `" + folder + "/` \\| (\\d+) \\|");
    ASSERT_TRUE(std::regex_search(readme, m, row)) << "no row in the README's Layout table";
    EXPECT_EQ(std::stoi(m[1]), layer[folder]);
  }
}

// The README's package list is tools/setup.sh's.
TEST(DocsCounts, SetupPackagesListedInReadme) {
  const std::string setup = readFile(kSource / "tools/setup.sh");
  std::set<std::string> script;
  const std::regex array(R"((\w+)_packages=\(([^)]*)\))"), word(R"([a-z0-9][a-z0-9+.-]*)");
  int arrays = 0;
  for (auto a = std::sregex_iterator(setup.begin(), setup.end(), array); a != std::sregex_iterator(); ++a, ++arrays) {
    const std::string list = (*a)[2];
    for (auto it = std::sregex_iterator(list.begin(), list.end(), word); it != std::sregex_iterator(); ++it) {
      script.insert(it->str());
    }
  }
  ASSERT_GE(arrays, 1) << "tools/setup.sh's NAME_packages=(...) arrays were not found";
  const std::string readme = readFile(kSource / "README.md");
  const std::size_t b = readme.find("<!-- setup-packages:begin -->"), e = readme.find("<!-- setup-packages:end -->");
  ASSERT_TRUE(b != std::string::npos && e != std::string::npos && b < e);
  const std::string block = readme.substr(b, e - b);
  std::set<std::string> listed;
  const std::regex code(R"(`([a-z0-9][a-z0-9+.-]*)`)");
  for (auto it = std::sregex_iterator(block.begin(), block.end(), code); it != std::sregex_iterator(); ++it) listed.insert((*it)[1]);
  EXPECT_EQ(listed, script) << "README 'Set-up' package list vs tools/setup.sh's *_packages=(...)";
}

// Figures and statements are labelled with dates and versions, never with how the project was made
// ("session 4", "Must show 1", "issue 16" of this project's tracker).
TEST(DocsWording, NoWorkPeriodLabels) {
  std::vector<std::string> files = userDocs();
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(kSource / "scenarios")) {
    if (e.path().extension() == ".yaml") files.push_back(fs::relative(e.path(), kSource).string());
  }
  const std::regex bad(R"((\b[Ss]ession \d)|(\b[Mm]ust show \d)|(\b[Hh]elpers?\b))");
  const std::regex issue(R"((\w*) issue \d+)");
  for (const std::string& f : files) {
    const std::vector<std::string> lines = splitLines(readFile(kSource / f));
    for (std::size_t i = 0; i < lines.size(); ++i) {
      std::smatch m;
      EXPECT_FALSE(std::regex_search(lines[i], m, bad)) << f << ":" << i + 1 << ": " << lines[i];
      // Another project's tracker ("fcl issue 623") is a reference; this project's is not.
      for (auto it = std::sregex_iterator(lines[i].begin(), lines[i].end(), issue); it != std::sregex_iterator(); ++it) {
        EXPECT_EQ((*it)[1], "fcl") << f << ":" << i + 1 << ": " << lines[i];
      }
    }
  }
}
}  // namespace test_docs
