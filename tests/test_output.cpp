// CsvWriter: the background writer thread (output.writer_thread) writes exactly what the
// synchronous writer (the default) writes,
// every value round-trips bitwise, the ring wraps around without losing or reordering rows, and
// write failures surface as OutputError without leaving a complete-looking file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "morpheus/io/output.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"
namespace test_output {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "morpheus_out_XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string readAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> columnNames(int n) {
  std::vector<std::string> c;
  for (int i = 0; i < n; ++i) c.push_back("c" + std::to_string(i));
  return c;
}

// Random doubles over many magnitudes and signs, with exact zeros, integers and extremes.
std::vector<double> randomRows(int rows, int cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-30, 30), kind(0, 19);
  std::vector<double> v(static_cast<std::size_t>(rows) * cols);
  for (double& x : v) {
    switch (kind(rng)) {
      case 0: x = 0.0; break;
      case 1: x = std::round(mant(rng) * 1000.0); break;
      case 2: x = std::numeric_limits<double>::denorm_min(); break;
      case 3: x = -std::numeric_limits<double>::max(); break;
      default: x = std::ldexp(mant(rng), expo(rng)); break;
    }
  }
  return v;
}

// Every cell of the CSV at p (after its header) reads back as data's value, bitwise (NaN as NaN).
void expectReadsBackBitwise(const fs::path& p, const std::vector<double>& data, int cols) {
  std::istringstream in(readAll(p));
  std::string line;
  std::getline(in, line);
  std::size_t k = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      ASSERT_LT(k, data.size());
      const double v = std::strtod(cell.c_str(), nullptr);
      if (std::isnan(data[k])) {
        EXPECT_TRUE(std::isnan(v)) << cell;
        EXPECT_EQ(std::signbit(v), std::signbit(data[k])) << "row " << k / cols << " col " << k % cols << ": " << cell;
      } else {
        ASSERT_EQ(std::memcmp(&v, &data[k], sizeof v), 0) << "row " << k / cols << " col " << k % cols << ": " << cell;
      }
      ++k;
    }
  }
  EXPECT_EQ(k, data.size());
}

}  // namespace

TEST(CsvWriter, BackgroundWriterMatchesSynchronousWriterAndRoundTrips) {
  TempDir tmp;
  const int cols = 60, rows = 2 * static_cast<int>(CsvWriter::kRingRows) + 37;  // wraps the ring twice
  const std::vector<double> data = randomRows(rows, cols, 7);
  const fs::path a = tmp.path / "bg.csv", b = tmp.path / "sync.csv";
  {
    CsvWriter bg(a.string(), columnNames(cols), true);
    CsvWriter sync(b.string(), columnNames(cols), false);
    for (int r = 0; r < rows; ++r) {
      bg.row(data.data() + static_cast<std::size_t>(r) * cols);
      sync.row(data.data() + static_cast<std::size_t>(r) * cols);
    }
    EXPECT_EQ(bg.rows(), rows);
    bg.finish();
    sync.finish();
  }
  const std::string text = readAll(a);
  EXPECT_EQ(text, readAll(b));
  EXPECT_FALSE(fs::exists(a.string() + ".partial"));
  // Parse back: header, then every value equal bitwise to what was written, in order.
  std::istringstream in(text);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.substr(0, 6), "c0,c1,");
  std::size_t k = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    int n = 0;
    while (std::getline(ls, cell, ',')) {
      ASSERT_LT(k, data.size());
      const double v = std::strtod(cell.c_str(), nullptr);
      ASSERT_EQ(std::memcmp(&v, &data[k], sizeof v), 0) << "row " << k / cols << " col " << k % cols << ": " << cell;
      ++k;
      ++n;
    }
    ASSERT_EQ(n, cols);
  }
  EXPECT_EQ(k, data.size());
}

// Columns that repeat their value from row to row reuse the cached text: the file must still
// read back every value bitwise, with repeats of -0.0, 0.0, NaN and values that differ in the
// last bit only (a stale cache would show).
TEST(CsvWriter, RepeatedValuesReadBackExactly) {
  TempDir tmp;
  const fs::path p = tmp.path / "repeat.csv";
  const int cols = 8, rows = 400;
  std::vector<double> data(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    double* v = &data[static_cast<std::size_t>(r) * cols];
    v[0] = 0.1 * r;                                  // changes every row
    v[1] = 606.5269985746719;                        // constant
    v[2] = (r / 7) % 2 ? -0.0 : 0.0;                 // sign of zero flips every 7 rows
    v[3] = std::nextafter(1.0, 2.0 * ((r / 3) % 2));  // 1 - ulp / 1 + ulp every 3 rows
    v[4] = r % 50 == 0 ? std::nan("") : 2.5;         // NaN now and then
    v[5] = r < 200 ? -1e-300 : 1e300;                 // one change
    v[6] = v[5];                                      // equal to the previous column
    v[7] = r % 2 ? v[6] : -v[6];                      // equal to it every other row
  }
  {
    CsvWriter w(p.string(), columnNames(cols));
    for (int r = 0; r < rows; ++r) w.row(&data[static_cast<std::size_t>(r) * cols]);
    w.finish();
  }
  expectReadsBackBitwise(p, data, cols);
}

// Columns equal to other columns of the same row (the row's table): each cell drawn from a pool
// of 12 special values (last-bit neighbours, both zeros, both NaNs, extremes) and 48 random ones,
// so that a row holds ~45 distinct values, most of them several times, in the table's 256 slots:
// about four probes per row pass a slot holding another value. Every cell reads back as the
// value written, bitwise (a NaN as a NaN of the same sign). 90 columns: near the most a row may
// have.
TEST(CsvWriter, EqualValuesAcrossColumnsReadBackExactly) {
  TempDir tmp;
  const fs::path p = tmp.path / "same_row.csv";
  const int cols = 90, rows = 300;
  const double x = 606.5269985746719;
  std::vector<double> pool = {x,   std::nextafter(x, 0.0), std::nextafter(x, 1e3), -x, 0.0, -0.0, std::nan(""),
                              -std::nan(""), 1e-300, 1e300, 0.1, 0.30000000000000004};
  const std::vector<double> random = randomRows(1, 48, 9);
  pool.insert(pool.end(), random.begin(), random.end());
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(pool.size()) - 1);
  std::vector<double> data(static_cast<std::size_t>(rows) * cols);
  for (double& v : data) v = pool[static_cast<std::size_t>(pick(rng))];
  {
    CsvWriter w(p.string(), columnNames(cols));
    for (int r = 0; r < rows; ++r) w.row(&data[static_cast<std::size_t>(r) * cols]);
    w.finish();
  }
  expectReadsBackBitwise(p, data, cols);
}

// The writer thread is slower than a producer that does nothing else: row() must wait for
// space instead of overwriting rows that are not written yet (checked by the content).
TEST(CsvWriter, FullRingWaitsAndKeepsEveryRow) {
  TempDir tmp;
  const int cols = 3, rows = 200000;
  const fs::path p = tmp.path / "many.csv";
  {
    CsvWriter w(p.string(), columnNames(cols), true);
    double v[3];
    for (int r = 0; r < rows; ++r) {
      v[0] = r;
      v[1] = -r;
      v[2] = 0.5 * r;
      w.row(v);
    }
    w.finish();
  }
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  int r = 0;
  while (std::getline(in, line)) {
    const std::string expect = std::to_string(r) + "," + (r ? "-" : "") + std::to_string(r) + ",";
    ASSERT_EQ(line.substr(0, expect.size()), expect) << "row " << r;
    ++r;
  }
  EXPECT_EQ(r, rows);
}

// A disk-full device behind the .partial file: the failure is an OutputError (from row() or
// finish()), in both modes, and the final name never appears.
TEST(CsvWriter, WriteFailureIsAnOutputErrorAndNoFinalFile) {
  if (!fs::exists("/dev/full")) GTEST_FAIL() << "/dev/full is needed for this test";
  for (bool background : {true, false}) {
    TempDir tmp;
    const fs::path p = tmp.path / "full.csv";
    fs::create_symlink("/dev/full", p.string() + ".partial");
    const std::vector<double> data = randomRows(1, 60, 3);
    bool thrown = false;
    try {
      CsvWriter w(p.string(), columnNames(60), background);
      for (int r = 0; r < 20000; ++r) w.row(data.data());  // about 1 MB of text
      w.finish();
    } catch (const OutputError& e) {
      thrown = true;
      EXPECT_NE(std::string(e.what()).find("write failed"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(thrown) << "background " << background;
    EXPECT_FALSE(fs::exists(p)) << "background " << background;
  }
}

// A writer destroyed without finish() (the run unwound) leaves only NAME.partial, holding every
// row given to it, in both modes.
TEST(CsvWriter, UnfinishedWriterLeavesOnlyPartialWithAllRows) {
  for (bool background : {false, true}) {
    TempDir tmp;
    const fs::path p = tmp.path / "unfinished.csv";
    {
      CsvWriter w(p.string(), columnNames(2), background);
      const double v[2] = {1.5, -2.0};
      for (int r = 0; r < 3000; ++r) w.row(v);
    }
    EXPECT_FALSE(fs::exists(p));
    const std::string text = readAll(p.string() + ".partial");
    std::size_t lines = 0;
    for (char ch : text) lines += ch == '\n';
    EXPECT_EQ(lines, 3001u) << "background " << background;  // header + rows
  }
}

// formatShortest is an independent implementation of fmt's "{}" for doubles (Dragonbox's
// shortest digits, then the layout): the two must produce the same text for every double.
// Random bit patterns cover every exponent, subnormals, NaN payloads and both signs; scaled
// normals and integers cover the fixed/exponent layout boundaries densely.
TEST(FormatShortest, SameTextAsFmtForEveryKindOfDouble) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::uint64_t> bits;
  std::normal_distribution<double> nd(0.0, 1.0);
  std::uniform_int_distribution<int> ex(-22, 22);
  long mismatches = 0, n = 0;
  std::string first;
  auto check = [&](double x) {
    char a[64];
    *formatShortest(x, a) = '\0';
    const std::string b = fmt::format("{}", x);
    ++n;
    if (b != a) {
      if (mismatches++ == 0) first = std::string(a) + " vs fmt " + b;
    }
  };
  for (int i = 0; i < 300000; ++i) {
    const std::uint64_t u = bits(rng);
    double x;
    std::memcpy(&x, &u, sizeof x);
    check(x);
    check(nd(rng) * std::pow(10.0, ex(rng)));
    check(std::round(nd(rng) * 1e6));
  }
  for (double x : {0.0, -0.0, 1.0, -1.0, 1e15, 1e16, 9999999999999998.0, 1e-4, 1e-5, 0.00012345, 123456789012345678.0,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::min(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), std::nan(""), -std::nan("")}) {
    check(x);
  }
  EXPECT_EQ(mismatches, 0) << "of " << n << "; first: " << first;
}

// Strings that are not UTF-8 (a scenario path, or text the loader let through) never make the
// summary writer throw: the bytes are replaced by U+FFFD and the summary is written.
TEST(Summary, NonUtf8StringsAreReplacedNotThrown) {
  TempDir tmp;
  Scenario s = loadScenario(std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/open_loop_hover.yaml", {"duration=0.05"});
  s.description = "caf\xe9 \xff\xfe";
  s.file = "/tmp/sc\xe9nario.yaml";
  RunOptions opt;
  opt.out_dir = tmp.path.string();
  RunResult r;
  ASSERT_NO_THROW(r = runScenario(s, opt));
  EXPECT_EQ(r.exit_code, 0);
  const std::string text = readAll(tmp.path / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(text);  // valid UTF-8 JSON
  EXPECT_EQ(j.at("description"), "caf\xef\xbf\xbd \xef\xbf\xbd\xef\xbf\xbd");
  EXPECT_EQ(j.at("scenario_file"), "/tmp/sc\xef\xbf\xbdnario.yaml");
  EXPECT_EQ(j.at("status"), "ok");
}

// One DirectoryLock per directory at a time (flock locks belong to the open file, so a second
// claim conflicts within one process too); the one turned away names the holder; released with
// its owner.
TEST(DirectoryLock, SecondClaimIsTurnedAwayUntilTheFirstEnds) {
  TempDir tmp;
  const std::string dir = tmp.path.string();
  {
    const DirectoryLock first(dir);
    try {
      const DirectoryLock second(dir);
      ADD_FAILURE() << "a second claim on " << dir << " succeeded";
    } catch (const DirectoryInUse& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(dir + ": output directory in use"), std::string::npos) << what;
      EXPECT_NE(what.find("pid " + std::to_string(::getpid()) + " on host "), std::string::npos) << what;
    }
  }
  EXPECT_NO_THROW(DirectoryLock again(dir));
}

// removeRunFiles removes an earlier run's files and their .partial forms, and nothing else.
TEST(RemoveRunFiles, RemovesOnlyTheRunsFiles) {
  TempDir tmp;
  for (const char* f : {"trajectory.csv", "summary.json", "trajectory.csv.partial", "summary.json.partial", "notes.txt",
                        "other.partial"}) {
    std::ofstream(tmp.path / f) << "x";
  }
  removeRunFiles(tmp.path.string());
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"notes.txt", "other.partial"}));
}
}  // namespace test_output
