#include "morpheus/output.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace morpheus {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;

std::string sysError(const std::string& what, const std::string& path) {
  return path + ": " + what + " (" + std::strerror(errno) + ")";
}
}  // namespace

CsvWriter::CsvWriter(std::string final_path, std::vector<std::string> columns)
    : final_path_(std::move(final_path)), partial_path_(final_path_ + ".partial"), columns_(std::move(columns)) {
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (!file_) throw OutputError(sysError("cannot create file", partial_path_));
  // The writer buffers rows itself; an unbuffered FILE writes each block with one write() and
  // never allocates a stdio buffer mid-run.
  std::setvbuf(file_, nullptr, _IONBF, 0);
  buffer_.reserve(kFlushBytes + 4096);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    buffer_ += columns_[i];
    buffer_ += (i + 1 == columns_.size()) ? '\n' : ',';
  }
}

CsvWriter::~CsvWriter() {
  if (file_) {
    // Not finished (an exception or a failed run unwound past us): keep what we have as .partial.
    if (!buffer_.empty()) std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
    std::fclose(file_);
  }
}

void CsvWriter::row(const double* values) {
  const std::size_t n = columns_.size();
  char text[40];  // shortest round-trip double: at most 24 characters
  for (std::size_t i = 0; i < n; ++i) {
    char* end = fmt::format_to(text, FMT_COMPILE("{}"), values[i]);
    *end++ = i + 1 == n ? '\n' : ',';
    buffer_.append(text, static_cast<std::size_t>(end - text));
  }
  ++rows_;
  if (buffer_.size() >= kFlushBytes) flushBuffer();
}

void CsvWriter::flushBuffer() {
  if (buffer_.empty()) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
    throw OutputError(sysError("write failed", partial_path_));
  }
  buffer_.clear();
}

void CsvWriter::finish() {
  if (!file_) return;
  flushBuffer();
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) throw OutputError(sysError("write failed", partial_path_));
  if (std::rename(partial_path_.c_str(), final_path_.c_str()) != 0) {
    throw OutputError(sysError("cannot rename to " + final_path_, partial_path_));
  }
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(sysError("cannot create file", tmp));
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !flushed || !closed) {
    std::remove(tmp.c_str());
    throw OutputError(sysError("write failed", tmp));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw OutputError(sysError("cannot rename to " + path, tmp));
  }
}

}  // namespace morpheus
