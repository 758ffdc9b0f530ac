#include "morpheus/output.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace morpheus {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;

std::string sysError(const std::string& what, const std::string& path) {
  return path + ": " + what + " (" + std::strerror(errno) + ")";
}
}  // namespace

CsvWriter::CsvWriter(std::string final_path, std::vector<std::string> columns, bool background)
    : final_path_(std::move(final_path)),
      partial_path_(final_path_ + ".partial"),
      columns_(std::move(columns)),
      background_(background) {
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
  if (background_) {
    ring_.assign(kRingRows * columns_.size(), 0.0);
    writer_ = std::thread([this] { writerLoop(); });
  }
}

CsvWriter::~CsvWriter() {
  stopWriter();
  if (file_) {
    // Not finished (an exception or a failed run unwound past us): keep what we have as .partial.
    if (!failed_.load()) flushBuffer();
    std::fclose(file_);
  }
}

void CsvWriter::stopWriter() {
  if (!writer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_.store(true);
  }
  data_cv_.notify_one();
  writer_.join();
}

void CsvWriter::throwWriteError() {
  errno = write_errno_;
  throw OutputError(sysError("write failed", partial_path_));
}

void CsvWriter::formatRow(const double* values) {
  const std::size_t n = columns_.size();
  char text[40];  // shortest round-trip double: at most 24 characters
  for (std::size_t i = 0; i < n; ++i) {
    char* end = fmt::format_to(text, FMT_COMPILE("{}"), values[i]);
    *end++ = i + 1 == n ? '\n' : ',';
    buffer_.append(text, static_cast<std::size_t>(end - text));
  }
}

void CsvWriter::row(const double* values) {
  const std::size_t n = columns_.size();
  ++rows_;
  if (!background_) {
    formatRow(values);
    if (buffer_.size() >= kFlushBytes && !flushBuffer()) {
      write_errno_ = errno;
      throwWriteError();
    }
    return;
  }
  if (failed_.load(std::memory_order_acquire)) throwWriteError();
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) == kRingRows) {
    // Ring full: wait for the writer (it also wakes us if it fails).
    std::unique_lock<std::mutex> lock(mutex_);
    space_cv_.wait(lock, [&] {
      return head - tail_.load(std::memory_order_acquire) < kRingRows || failed_.load(std::memory_order_acquire);
    });
    if (failed_.load(std::memory_order_acquire)) throwWriteError();
  }
  double* slot = ring_.data() + (head % kRingRows) * n;
  for (std::size_t i = 0; i < n; ++i) slot[i] = values[i];
  head_.store(head + 1, std::memory_order_release);
  // Wake the writer once per batch; it also wakes by itself every few milliseconds.
  if ((head + 1) % 64 == 0) data_cv_.notify_one();
}

void CsvWriter::writerLoop() {
  const std::size_t n = columns_.size();
  for (;;) {
    std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    std::uint64_t head = head_.load(std::memory_order_acquire);
    if (head == tail) {
      if (done_.load(std::memory_order_acquire)) {
        // done_ is set after the last row was published: a final look at head_ decides.
        if (head_.load(std::memory_order_acquire) == tail) break;
        continue;
      }
      std::unique_lock<std::mutex> lock(mutex_);
      data_cv_.wait_for(lock, std::chrono::milliseconds(5), [&] {
        return done_.load(std::memory_order_acquire) || head_.load(std::memory_order_acquire) != tail;
      });
      continue;
    }
    for (; tail != head; ++tail) {
      if (!failed_.load(std::memory_order_relaxed)) {
        formatRow(ring_.data() + (tail % kRingRows) * n);
        if (buffer_.size() >= kFlushBytes && !flushBuffer()) {
          write_errno_ = errno;
          failed_.store(true, std::memory_order_release);
        }
      }
      tail_.store(tail + 1, std::memory_order_release);
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);  // pairs with the producer's wait
    }
    space_cv_.notify_one();
  }
  if (!failed_.load(std::memory_order_relaxed) && !flushBuffer()) {
    write_errno_ = errno;
    failed_.store(true, std::memory_order_release);
  }
}

bool CsvWriter::flushBuffer() {
  if (buffer_.empty()) return true;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size();
  buffer_.clear();
  return ok;
}

void CsvWriter::finish() {
  if (!file_) return;
  stopWriter();
  if (failed_.load()) throwWriteError();
  if (!flushBuffer()) {
    write_errno_ = errno;
    throwWriteError();
  }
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
