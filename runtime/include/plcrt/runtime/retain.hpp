#pragma once
// Retained state: the state of the blocks a diagram's `retain:` section names, saved so that it
// outlives the process (a crash, a power cut, a restart after an update) and restored at start.
//
// Capture: at a scan boundary the scan thread copies the retained ranges of the state arenas
// into a preallocated buffer, when (and only when) the service thread asked for it: two atomics,
// no allocation, no syscall, no lock (RetainCapture).
//
// File: little-endian, self-describing, one CRC over all of it:
//   magic "PLCRTRT1" (8) | format version u32 | diagram identity u32 | generation u64 |
//   body length u64 | body | CRC-32 u32 (Boost.CRC's crc_32_type, the zlib/PNG polynomial)
//   body = tick i64 | diagram name | entry count u32 | entries
//   entry = block path | block type | element name | kind u8 (0 reals, 1 words) | count u32 |
//           count values of 8 bytes (a double's IEEE-754 bits, or a word)
//   strings = length u16 | bytes
// Entries are keyed by block path + type + element name, so a value is matched to its meaning
// (an integral, a parameter estimate) and not to an offset that a changed diagram moves.
//
// Two generations: FILE holds the newest, FILE.prev the one before. A save writes FILE.tmp,
// fsyncs it, renames FILE to FILE.prev, renames FILE.tmp to FILE and fsyncs the directory; a
// crash at any point leaves at least one whole generation. Restore takes the newest valid one.
#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "plcrt/runtime/diagram.hpp"

namespace plcrt {

class Executor;

// One retained block, as ranges of the executor's state arenas.
struct RetainedBlock {
  int block = -1;  // index into Diagram::blocks()
  std::string path, type;
  std::vector<StateElement> elements;
  int x_offset = 0, x_size = 0, w_offset = 0, w_size = 0;
};

// What a diagram retains. identity() is a CRC-32 of the schema (paths, types, element names,
// kinds and sizes): equal identities mean a file restores without a single dropped value.
class RetainPlan {
 public:
  explicit RetainPlan(const Diagram& d);
  const std::vector<RetainedBlock>& blocks() const { return blocks_; }
  std::uint32_t identity() const { return identity_; }
  std::size_t reals() const { return reals_; }
  std::size_t words() const { return words_; }
  bool empty() const { return blocks_.empty(); }
  const std::string& diagram_name() const { return diagram_; }

 private:
  std::vector<RetainedBlock> blocks_;
  std::uint32_t identity_ = 0;
  std::size_t reals_ = 0, words_ = 0;
  std::string diagram_;
};

struct RetainEntry {
  std::string path, type, element;
  bool word = false;
  std::vector<double> x;           // reals
  std::vector<std::uint64_t> w;    // words
  std::size_t size() const { return word ? w.size() : x.size(); }
};

// A snapshot of retained state: what a file holds, or what a capture copied.
struct RetainImage {
  std::uint64_t generation = 0;
  std::uint32_t diagram_id = 0;
  std::int64_t tick = 0;  // the scan after which it was captured
  std::string diagram;    // the diagram's name
  std::vector<RetainEntry> entries;
};

constexpr std::uint32_t kRetainFormatVersion = 1;

// Encoding and decoding; decode() checks magic, version, length and CRC, and every length
// inside, and returns false with a reason (never reads past the buffer).
std::vector<unsigned char> encode_retain(const RetainImage& img);
bool decode_retain(std::span<const unsigned char> bytes, RetainImage& out, std::string& error);

// The scan-boundary handshake. request() (service thread) asks for a copy; capture() (scan
// thread, after a scan) copies the retained state if asked; ready() (service thread) says the
// copy is whole, take() builds the image from it and makes the capture idle again.
class RetainCapture {
 public:
  explicit RetainCapture(const RetainPlan& plan);
  void request();
  void capture(const Executor& ex) noexcept;
  bool ready() const { return state_.load(std::memory_order_acquire) == kReady; }
  bool pending() const { return state_.load(std::memory_order_acquire) != kIdle; }
  RetainImage take(std::uint64_t generation);
  const RetainPlan& plan() const { return plan_; }

 private:
  enum : int { kIdle = 0, kRequested = 1, kReady = 2 };
  const RetainPlan& plan_;
  std::atomic<int> state_{kIdle};
  std::vector<double> x_;
  std::vector<std::uint64_t> w_;
  std::int64_t tick_ = 0;
};

// The image of `ex`'s retained state as it is now (between scans, or on the virtual clock).
RetainImage snapshot_retain(const RetainPlan& plan, const Executor& ex, std::uint64_t generation);

// Saving: FILE.tmp, fsync, FILE -> FILE.prev, FILE.tmp -> FILE, fsync of the directory. On any
// failure (a full disk, a read-only directory) returns false with the reason; FILE and
// FILE.prev are then as they were.
bool save_retain(const std::string& path, const RetainImage& img, std::string& error);

// Loading: the newest valid generation of FILE and FILE.prev.
struct RetainLoad {
  std::optional<RetainImage> image;
  std::string source;                 // the file it came from
  bool any_file = false;              // FILE or FILE.prev exists
  std::vector<std::string> problems;  // a file that exists and did not decode, with the reason
};
RetainLoad load_retain(const std::string& path);

// What restoring did, block by block.
struct RetainReport {
  bool restored = false;
  std::uint64_t generation = 0;
  std::vector<std::string> restored_blocks;
  std::vector<std::string> dropped;       // "path" (the block is gone or changed type) or "path.element"
  std::vector<std::string> cold_started;  // retained blocks left at their initial state
  std::vector<std::string> messages;      // one line per dropped or cold-started item: why
};

// Writes the matching entries of `img` into `ex`'s state arenas (between scans). A retained
// block is restored only when the file holds exactly its elements (names, kinds, sizes) under
// its type; otherwise it keeps its initial state and is reported cold-started.
RetainReport apply_retain(const RetainPlan& plan, const RetainImage& img, Executor& ex);

// Human-readable and JSON views of a retain file, for `plcrt retain show`.
std::string describe_retain(const RetainImage& img, const std::string& source);

}  // namespace plcrt
