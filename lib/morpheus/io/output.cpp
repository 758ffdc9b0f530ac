#include "morpheus/io/output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <ctime>

namespace morpheus {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;
constexpr std::size_t kMaxFieldBytes = 25;  // formatShortest's longest text and a separator
constexpr std::size_t kFormatRoom = 48;     // formatShortest's room after its last character

std::string sysError(const std::string& what, const std::string& path) {
  return path + ": " + what + " (" + std::strerror(errno) + ")";
}
}  // namespace

CsvWriter::CsvWriter(std::string final_path, std::vector<std::string> columns, bool background)
    : final_path_(std::move(final_path)),
      partial_path_(final_path_ + ".partial"),
      columns_(std::move(columns)),
      background_(background) {
  if (columns_.size() > kSlots / 2) {
    throw std::invalid_argument("CsvWriter: at most " + std::to_string(kSlots / 2) + " columns");
  }
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (!file_) throw OutputError(sysError("cannot create file", partial_path_));
  // The writer buffers rows itself; an unbuffered FILE writes each block with one write() and
  // never allocates a stdio buffer mid-run.
  std::setvbuf(file_, nullptr, _IONBF, 0);
  buffer_.reserve(kFlushBytes + columns_.size() * kMaxFieldBytes + kFormatRoom);
  cache_.assign(columns_.size(), FieldCache{});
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

namespace {
// "00".."99"
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";
}  // namespace

char* formatShortest(double v, char* p) {
  if (!std::isfinite(v)) {  // as fmt: "nan", "-nan", "inf", "-inf"
    if (std::signbit(v)) *p++ = '-';
    const char* word = std::isnan(v) ? "nan" : "inf";
    p[0] = word[0];
    p[1] = word[1];
    p[2] = word[2];
    return p + 3;
  }
  if (std::signbit(v)) {
    *p++ = '-';
    v = -v;
  }
  if (v == 0.0) {
    *p++ = '0';
    return p;
  }
  // The shortest decimal significand s and exponent e with s 10^e round-tripping to v (Dragonbox,
  // the algorithm behind fmt's "{}"), then fmt's layout for it.
  const auto dec = fmt::detail::dragonbox::to_decimal(v);
  // The significand has at most 17 digits: write it as 9 + 8 digits with independent 32-bit
  // divisions (short dependency chains), then skip the 17 - n leading zeros. Digits are moved with
  // fixed-size copies (no memmove calls); hence the room the caller leaves after p.
  const std::uint64_t s = dec.significand;
  // Its digit count without a loop: floor(log10(2^bit_width)) via 1233 / 4096 ~ log10(2), plus
  // one if s reaches the next power of ten.
  static constexpr std::uint64_t kPow10[18] = {1ull,
                                               10ull,
                                               100ull,
                                               1000ull,
                                               10000ull,
                                               100000ull,
                                               1000000ull,
                                               10000000ull,
                                               100000000ull,
                                               1000000000ull,
                                               10000000000ull,
                                               100000000000ull,
                                               1000000000000ull,
                                               10000000000000ull,
                                               100000000000000ull,
                                               1000000000000000ull,
                                               10000000000000000ull,
                                               100000000000000000ull};
  const int bits = 64 - __builtin_clzll(s);  // s > 0
  const int guess = (bits * 1233) >> 12;
  const int n = guess + (s >= kPow10[guess] ? 1 : 0);
  char digits[48];  // 17 digits used; the rest only read by the fixed-size copies (never output)
  const auto hi = static_cast<std::uint32_t>(s / 100000000u);
  const auto lo = static_cast<std::uint32_t>(s % 100000000u);
  auto write4 = [](std::uint32_t x, char* out) {  // exactly 4 digits of x < 10000
    const std::uint32_t a = x / 100, b = x % 100;
    std::memcpy(out, kDigitPairs + 2 * a, 2);
    std::memcpy(out + 2, kDigitPairs + 2 * b, 2);
  };
  digits[0] = static_cast<char>('0' + hi / 100000000u);
  write4((hi / 10000u) % 10000u, digits + 1);
  write4(hi % 10000u, digits + 5);
  write4(lo / 10000u, digits + 9);
  write4(lo % 10000u, digits + 13);
  const char* d = digits + 17 - n;  // skip the leading zeros
  const int e = dec.exponent;
  const int lead = e + n - 1;  // decimal exponent of the leading digit
  auto put = [&p](const char* src, int count) {  // count <= 17; copies 24 bytes
    std::memcpy(p, src, 24);
    p += count;
  };
  if (lead < -4 || lead >= 16) {
    *p++ = d[0];
    if (n > 1) {
      *p++ = '.';
      put(d + 1, n - 1);
    }
    *p++ = 'e';
    int x = lead;
    *p++ = x < 0 ? '-' : '+';
    if (x < 0) x = -x;
    if (x >= 100) {
      *p++ = static_cast<char>('0' + x / 100);
      x %= 100;
    }
    *p++ = kDigitPairs[2 * x];
    *p++ = kDigitPairs[2 * x + 1];
  } else if (e >= 0) {  // an integer: the digits and e (< 16) zeros
    put(d, n);
    std::memset(p, '0', 16);
    p += e;
  } else if (lead >= 0) {  // the point inside the digits
    put(d, lead + 1);
    *p++ = '.';
    put(d + lead + 1, n - lead - 1);
  } else {  // 0.000ddd
    *p++ = '0';
    *p++ = '.';
    std::memset(p, '0', 4);
    p += -lead - 1;  // at most 4 zeros
    put(d, n);
  }
  return p;
}

void CsvWriter::formatRow(const double* values) {
  // Format straight into the buffer: room for the widest row, then trimmed to what was written.
  const std::size_t n = columns_.size();
  const std::size_t old = buffer_.size();
  buffer_.resize(old + n * kMaxFieldBytes + kFormatRoom);
  char* const start = &buffer_[old];
  char* p = start;
  // This row's values so far, by bit pattern (open addressing; a slot is empty unless stamped
  // with this row's number): a value that another column of the row already has (a co-axial
  // pair's equal speeds, arms alike by symmetry) reuses that column's text.
  if (++row_stamp_ == 0) {  // wrapped: no slot may look current
    for (RowSlot& slot : slots_) slot.stamp = 0;
    row_stamp_ = 1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, &values[i], sizeof bits);
    FieldCache& c = cache_[i];
    if (c.length > 0 && bits == c.bits) {
      // Bitwise the value of the previous row (a held setpoint, a flag, a servo at its stop).
      // Not entered in the row's table: a column equal to it mostly repeats its value too.
      std::memcpy(p, c.text, sizeof c.text);
      p += c.length;
    } else {
      std::size_t h = static_cast<std::size_t>((bits * 0x9E3779B97F4A7C15ull) >> (64 - kSlotBits));
      int same_column = -1;
      for (; slots_[h].stamp == row_stamp_; h = (h + 1) & (kSlots - 1)) {
        if (slots_[h].bits == bits) {
          same_column = slots_[h].column;
          break;
        }
      }
      if (same_column >= 0) {
        c = cache_[static_cast<std::size_t>(same_column)];
        std::memcpy(p, c.text, sizeof c.text);
        p += c.length;
      } else {
        char* const field = p;
        p = formatShortest(values[i], p);
        c.bits = bits;
        c.length = static_cast<std::uint8_t>(p - field);
        std::memcpy(c.text, field, sizeof c.text);
        slots_[h] = RowSlot{bits, row_stamp_, static_cast<int>(i)};
      }
    }
    *p++ = i + 1 == n ? '\n' : ',';
  }
  buffer_.resize(old + static_cast<std::size_t>(p - start));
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
    // Ring full: wake the writer and wait until it has drained half the ring (few switches when
    // it only gets a core while we wait); it also wakes us if it fails.
    data_cv_.notify_one();
    std::unique_lock<std::mutex> lock(mutex_);
    space_cv_.wait(lock, [&] {
      return head - tail_.load(std::memory_order_acquire) <= kRingRows / 2 || failed_.load(std::memory_order_acquire);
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
  const std::size_t written = std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  bytes_ += static_cast<long>(written);
  const bool ok = written == buffer_.size();
  buffer_.clear();
  return ok;
}

void CsvWriter::finish() {
  close();
  commit();
}

void CsvWriter::close() {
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
  closed_ = true;
}

void CsvWriter::commit() {
  if (!closed_) return;
  closed_ = false;
  // A previous run's file goes first: renaming over it makes ext4 write the new file out at once
  // (auto_da_alloc, its safeguard for replace-by-rename against power loss; ~1.5 ms per run
  // here). The price: for a moment there is no trajectory.csv, and after a power loss soon after
  // the run the file system may keep a short file (a crash of this process still leaves only
  // .partial). unlink, not remove: never a directory.
  ::unlink(final_path_.c_str());
  if (std::rename(partial_path_.c_str(), final_path_.c_str()) != 0) {
    throw OutputError(sysError("cannot rename to " + final_path_, partial_path_));
  }
}

void writePartialFile(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(sysError("cannot create file", tmp));
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_errno = errno;
  const bool flushed = std::fflush(f) == 0;
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !flushed || !closed) {
    if (!wrote) errno = write_errno;
    const std::string message = sysError("write failed", tmp);
    std::remove(tmp.c_str());
    throw OutputError(message);
  }
}

void commitFile(const std::string& path) {
  const std::string tmp = path + ".partial";
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string message = sysError("cannot rename to " + path, tmp);
    std::remove(tmp.c_str());
    throw OutputError(message);
  }
}

void removeRunFiles(const std::string& dir) {
  for (const char* name : kRunFiles) {
    for (const std::string& path : {dir + "/" + name, dir + "/" + name + ".partial"}) {
      // unlink, not remove: never a directory (a later write then fails with a clear message)
      if (::unlink(path.c_str()) != 0 && errno != ENOENT && errno != EISDIR) {
        throw OutputError(sysError("cannot remove an earlier run's file", path));
      }
    }
  }
}

namespace {
// "pid 123 on host NAME since 2026-12-16T17:48:31Z"
std::string holderText() {
  char host[256] = "?";
  if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
  host[sizeof host - 1] = '\0';
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  char when[32] = "?";
  if (::gmtime_r(&now, &utc)) std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return fmt::format("pid {} on host {} since {}", ::getpid(), host, when);
}

std::string readHolder(int fd) {
  char text[512];
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  std::string s(text, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "a run that is just starting" : s;
}
}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir) {
  const std::string path = dir + "/" + kFileName;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) throw OutputError(sysError("cannot create the lock file", path));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string holder = err == EWOULDBLOCK ? readHolder(fd_) : "";
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) {
      errno = err;
      throw OutputError(sysError("cannot lock", path));
    }
    throw DirectoryInUse(dir + ": output directory in use by another run (" + holder +
                         "); wait for it to end or choose another directory with --out");
  }
  // Who holds it, for the message of a run turned away. Best effort: the lock is what counts.
  const std::string text = holderText() + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, text.data(), text.size(), 0);
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

}  // namespace morpheus
