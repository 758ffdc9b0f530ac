// Output files, written so that no crash leaves a half-written file posing as complete: each is
// written to "NAME.partial" in the same directory and renamed to NAME when it is complete.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace morpheus {

// Output-side failures (directory not creatable, disk full). Maps to exit code 2.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Streaming CSV writer: fixed columns, rows of doubles formatted shortest-round-trip with fmt,
// buffered in memory and written in blocks. Memory use is independent of the number of rows.
class CsvWriter {
 public:
  CsvWriter(std::string final_path, std::vector<std::string> columns);
  ~CsvWriter();  // an unfinished writer leaves NAME.partial behind (never NAME)
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  std::size_t numColumns() const { return columns_.size(); }
  // values must hold numColumns() entries.
  void row(const double* values);
  // Flush, close and rename to the final name.
  void finish();
  long rows() const { return rows_; }

 private:
  void flushBuffer();
  std::string final_path_;
  std::string partial_path_;
  std::vector<std::string> columns_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  long rows_ = 0;
};

// Write `content` to `path` atomically (temporary file + rename).
void writeFileAtomic(const std::string& path, const std::string& content);

}  // namespace morpheus
