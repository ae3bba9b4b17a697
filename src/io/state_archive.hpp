#pragma once
// The byte image of a run's state for checkpoints. One function per class, `checkpoint(StateArchive&)`,
// both writes and reads (the archive knows which), so saving and restoring cannot drift apart.
//
// Layout: a sequence of records, each [u32 tag length][tag][u32 element size][u64 count][bytes];
// the file adds a magic line in front and an FNV-1a checksum behind (io/checkpoint_file). A reader
// checks every tag and element size against what the code expects, so a checkpoint from another
// version or scenario is refused with a message instead of being misread.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace granseg {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class StateArchive {
 public:
  static StateArchive for_writing() { return StateArchive(false, {}, {}); }
  static StateArchive for_reading(std::string bytes, std::string source) {
    return StateArchive(true, std::move(bytes), std::move(source));
  }
  bool reading() const { return reading_; }

  template <class T>
    requires std::is_trivially_copyable_v<T>
  void field(std::string_view tag, T& value) {
    record(tag, sizeof(T), 1, &value);
  }
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void field(std::string_view tag, std::vector<T>& values) {
    if (reading_) values.resize(peek_count(tag, sizeof(T)));
    record(tag, sizeof(T), values.size(), values.data());
  }
  void field(std::string_view tag, std::string& text) {
    if (reading_) text.resize(peek_count(tag, 1));
    record(tag, 1, text.size(), text.data());
  }
  // Reading: a value that must equal what the running code has (sizes, counts, config).
  template <class T>
  void expect(std::string_view tag, const T& value) {
    T stored = value;
    field(tag, stored);
    if (reading_ && !(stored == value)) throw error(std::string("'") + std::string(tag) + "' differs from this run's");
  }

  const std::string& bytes() const { return bytes_; }
  // Reading: every record was consumed.
  void expect_end() const {
    if (pos_ != bytes_.size()) throw error("unread data at the end");
  }

 private:
  StateArchive(bool reading, std::string bytes, std::string source)
      : reading_(reading), bytes_(std::move(bytes)), source_(std::move(source)) {}

  CheckpointError error(const std::string& what) const {
    return CheckpointError("checkpoint " + source_ + ": " + what);
  }
  void put(const void* p, std::size_t n) {
    if (n) bytes_.append(static_cast<const char*>(p), n);
  }
  void get(void* p, std::size_t n) {
    if (bytes_.size() - pos_ < n) throw error("truncated");
    if (n == 0) return;
    std::memcpy(p, bytes_.data() + pos_, n);
    pos_ += n;
  }
  // Reads a record header without consuming it and returns its element count.
  std::uint64_t peek_count(std::string_view tag, std::uint32_t elem) {
    const std::size_t saved = pos_;
    const std::uint64_t count = header(tag, elem);
    pos_ = saved;
    return count;
  }
  std::uint64_t header(std::string_view tag, std::uint32_t elem) {
    std::uint32_t len = 0, size = 0;
    std::uint64_t count = 0;
    get(&len, sizeof len);
    if (len > 256 || bytes_.size() - pos_ < len) throw error("corrupt record header");
    const std::string_view found(bytes_.data() + pos_, len);
    if (found != tag) {
      throw error("expected record '" + std::string(tag) + "', found '" + std::string(found) + "'");
    }
    pos_ += len;
    get(&size, sizeof size);
    get(&count, sizeof count);
    if (size != elem) throw error("record '" + std::string(tag) + "' has elements of another size");
    if (count > (bytes_.size() - pos_) / (elem ? elem : 1)) throw error("record '" + std::string(tag) + "' is truncated");
    return count;
  }
  void record(std::string_view tag, std::uint32_t elem, std::uint64_t count, void* data) {
    if (reading_) {
      if (header(tag, elem) != count) throw error("record '" + std::string(tag) + "' has another length");
      get(data, elem * count);
      return;
    }
    const auto len = static_cast<std::uint32_t>(tag.size());
    put(&len, sizeof len);
    put(tag.data(), tag.size());
    put(&elem, sizeof elem);
    put(&count, sizeof count);
    put(data, elem * count);
  }

  bool reading_;
  std::string bytes_;
  std::string source_;
  std::size_t pos_ = 0;
};

}  // namespace granseg
