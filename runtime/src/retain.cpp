#include "plcrt/runtime/retain.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "plcrt/runtime/executor.hpp"

namespace plcrt {
namespace {

constexpr char kMagic[8] = {'P', 'L', 'C', 'R', 'T', 'R', 'T', '1'};
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8;

std::uint32_t crc32_of(std::span<const unsigned char> b) {
  boost::crc_32_type c;
  c.process_bytes(b.data(), b.size());
  return c.checksum();
}

struct Writer {
  std::vector<unsigned char> out;
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) { for (int i = 0; i < 2; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i))); }
  void u32(std::uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i))); }
  void u64(std::uint64_t v) { for (int i = 0; i < 8; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i))); }
  void str(const std::string& s) {
    const std::size_t n = std::min<std::size_t>(s.size(), 0xffff);
    u16(static_cast<std::uint16_t>(n));
    out.insert(out.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n));
  }
};

struct Reader {
  std::span<const unsigned char> b;
  std::size_t pos = 0;
  bool ok = true;
  bool need(std::size_t n) {
    if (!ok || b.size() - pos < n) ok = false;
    return ok;
  }
  std::uint64_t le(int bytes) {
    if (!need(static_cast<std::size_t>(bytes))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(b[pos + static_cast<std::size_t>(i)]) << (8 * i);
    pos += static_cast<std::size_t>(bytes);
    return v;
  }
  std::string str() {
    const auto n = static_cast<std::size_t>(le(2));
    if (!need(n)) return {};
    std::string s(reinterpret_cast<const char*>(b.data() + pos), n);
    pos += n;
    return s;
  }
};

std::uint64_t bits_of(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}
double double_of(std::uint64_t u) {
  double d;
  std::memcpy(&d, &u, sizeof d);
  return d;
}

bool same_elements(const std::vector<StateElement>& a, const std::vector<StateElement>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].name != b[i].name || a[i].size != b[i].size || a[i].word != b[i].word) return false;
  return true;
}

std::string errno_text(const std::string& what, const std::string& path) { return what + " " + path + ": " + std::strerror(errno); }

}  // namespace

RetainPlan::RetainPlan(const Diagram& d) : diagram_(d.name()) {
  boost::crc_32_type crc;
  for (int b : d.retained()) {
    const auto& cb = d.blocks()[static_cast<std::size_t>(b)];
    RetainedBlock rb;
    rb.block = b;
    rb.path = cb.name;
    rb.type = cb.type;
    rb.elements = cb.block->state_elements();
    rb.x_offset = cb.state_real_offset;
    rb.x_size = cb.block->state_reals();
    rb.w_offset = cb.state_word_offset;
    rb.w_size = cb.block->state_words();
    reals_ += static_cast<std::size_t>(rb.x_size);
    words_ += static_cast<std::size_t>(rb.w_size);
    std::string schema = rb.path + '\0' + rb.type + '\0';
    for (const auto& e : rb.elements) schema += e.name + (e.word ? ":w" : ":x") + std::to_string(e.size) + '\0';
    crc.process_bytes(schema.data(), schema.size());
    blocks_.push_back(std::move(rb));
  }
  identity_ = crc.checksum();
}

std::vector<unsigned char> encode_retain(const RetainImage& img) {
  Writer body;
  body.u64(static_cast<std::uint64_t>(img.tick));
  body.str(img.diagram);
  body.u32(static_cast<std::uint32_t>(img.entries.size()));
  for (const auto& e : img.entries) {
    body.str(e.path);
    body.str(e.type);
    body.str(e.element);
    body.u8(e.word ? 1 : 0);
    body.u32(static_cast<std::uint32_t>(e.size()));
    if (e.word) for (auto v : e.w) body.u64(v);
    else for (double v : e.x) body.u64(bits_of(v));
  }
  Writer w;
  // Byte by byte, not vector::insert of the char array: GCC 12 at -O1 (the sanitizer builds)
  // warns a false -Wstringop-overflow on that insert into an empty vector.
  w.out.reserve(kHeader + body.out.size() + 4);
  for (char c : kMagic) w.u8(static_cast<std::uint8_t>(c));
  w.u32(kRetainFormatVersion);
  w.u32(img.diagram_id);
  w.u64(img.generation);
  w.u64(body.out.size());
  w.out.insert(w.out.end(), body.out.begin(), body.out.end());
  w.u32(crc32_of(w.out));
  return w.out;
}

bool decode_retain(std::span<const unsigned char> bytes, RetainImage& out, std::string& error) {
  if (bytes.size() < kHeader + 4) {
    error = "too short for a retain file (" + std::to_string(bytes.size()) + " bytes, the header alone is " + std::to_string(kHeader + 4) + ")";
    return false;
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    error = "not a plcrt retain file (the magic bytes differ)";
    return false;
  }
  Reader r{bytes, 8};
  const auto version = static_cast<std::uint32_t>(r.le(4));
  if (version != kRetainFormatVersion) {
    error = "retain format version " + std::to_string(version) + ", this plcrt reads version " + std::to_string(kRetainFormatVersion);
    return false;
  }
  RetainImage img;
  img.diagram_id = static_cast<std::uint32_t>(r.le(4));
  img.generation = r.le(8);
  const std::uint64_t len = r.le(8);
  if (len != bytes.size() - kHeader - 4) {
    error = "the header says " + std::to_string(len) + " body bytes, the file has " + std::to_string(bytes.size() - kHeader - 4) +
            " (truncated or appended to)";
    return false;
  }
  const std::uint32_t want = static_cast<std::uint32_t>(Reader{bytes, bytes.size() - 4}.le(4));
  const std::uint32_t got = crc32_of(bytes.subspan(0, bytes.size() - 4));
  if (want != got) {
    std::ostringstream m;
    m << std::hex << "CRC mismatch (stored 0x" << want << ", computed 0x" << got << "): the file is corrupt";
    error = m.str();
    return false;
  }
  Reader b{bytes.subspan(0, bytes.size() - 4), kHeader};
  img.tick = static_cast<std::int64_t>(b.le(8));
  img.diagram = b.str();
  const auto n = static_cast<std::uint32_t>(b.le(4));
  for (std::uint32_t i = 0; b.ok && i < n; ++i) {
    RetainEntry e;
    e.path = b.str();
    e.type = b.str();
    e.element = b.str();
    const auto kind = b.le(1);
    const auto count = static_cast<std::size_t>(b.le(4));
    if (kind > 1) {
      error = "entry " + std::to_string(i) + " (" + e.path + "." + e.element + ") has kind " + std::to_string(kind) + ", expected 0 or 1";
      return false;
    }
    if (!b.need(count * 8)) break;
    e.word = kind == 1;
    if (e.word) { e.w.resize(count); for (auto& v : e.w) v = b.le(8); }
    else { e.x.resize(count); for (auto& v : e.x) v = double_of(b.le(8)); }
    img.entries.push_back(std::move(e));
  }
  if (!b.ok || b.pos != b.b.size()) {
    error = "the body does not parse as " + std::to_string(n) + " entries (a CRC-valid file written by another program?)";
    return false;
  }
  out = std::move(img);
  return true;
}

RetainCapture::RetainCapture(const RetainPlan& plan) : plan_(plan), x_(plan.reals()), w_(plan.words()) {}

void RetainCapture::request() {
  int idle = kIdle;
  state_.compare_exchange_strong(idle, kRequested, std::memory_order_acq_rel);
}

void RetainCapture::capture(const Executor& ex) noexcept {
  if (state_.load(std::memory_order_acquire) != kRequested) return;
  const auto xs = ex.state_reals();
  const auto xw = ex.state_words();
  std::size_t xi = 0, wi = 0;
  for (const auto& rb : plan_.blocks()) {
    std::copy_n(xs.begin() + rb.x_offset, rb.x_size, x_.begin() + static_cast<std::ptrdiff_t>(xi));
    std::copy_n(xw.begin() + rb.w_offset, rb.w_size, w_.begin() + static_cast<std::ptrdiff_t>(wi));
    xi += static_cast<std::size_t>(rb.x_size);
    wi += static_cast<std::size_t>(rb.w_size);
  }
  tick_ = ex.tick();
  state_.store(kReady, std::memory_order_release);  // the copy is whole before it is ready
}

namespace {
RetainImage image_of(const RetainPlan& plan, std::span<const double> x, std::span<const std::uint64_t> w, bool packed,
                     std::int64_t tick, std::uint64_t generation) {
  RetainImage img;
  img.generation = generation;
  img.diagram_id = plan.identity();
  img.tick = tick;
  img.diagram = plan.diagram_name();
  std::size_t xi = 0, wi = 0;
  for (const auto& rb : plan.blocks()) {
    const std::size_t xb = packed ? xi : static_cast<std::size_t>(rb.x_offset);
    const std::size_t wb = packed ? wi : static_cast<std::size_t>(rb.w_offset);
    for (const auto& el : rb.elements) {
      RetainEntry e{rb.path, rb.type, el.name, el.word, {}, {}};
      const auto off = static_cast<std::size_t>(el.offset), n = static_cast<std::size_t>(el.size);
      if (el.word) e.w.assign(w.begin() + static_cast<std::ptrdiff_t>(wb + off), w.begin() + static_cast<std::ptrdiff_t>(wb + off + n));
      else e.x.assign(x.begin() + static_cast<std::ptrdiff_t>(xb + off), x.begin() + static_cast<std::ptrdiff_t>(xb + off + n));
      img.entries.push_back(std::move(e));
    }
    xi += static_cast<std::size_t>(rb.x_size);
    wi += static_cast<std::size_t>(rb.w_size);
  }
  return img;
}
}  // namespace

RetainImage RetainCapture::take(std::uint64_t generation) {
  RetainImage img = image_of(plan_, x_, w_, true, tick_, generation);
  state_.store(kIdle, std::memory_order_release);
  return img;
}

RetainImage snapshot_retain(const RetainPlan& plan, const Executor& ex, std::uint64_t generation) {
  return image_of(plan, ex.state_reals(), ex.state_words(), false, ex.tick(), generation);
}

bool save_retain(const std::string& path, const RetainImage& img, std::string& error) {
  namespace fs = std::filesystem;
  const std::vector<unsigned char> bytes = encode_retain(img);
  const std::string tmp = path + ".tmp", prev = path + ".prev";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = errno_text("cannot create", tmp);
    return false;
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      error = errno_text("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    error = errno_text("cannot fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  }
  if (::close(fd) != 0) {
    error = errno_text("cannot close", tmp);
    ::unlink(tmp.c_str());
    return false;
  }
  // The newest whole generation becomes the previous one, then the new one takes its name.
  // Between the two renames FILE is absent and FILE.prev holds the newest whole generation.
  if (::access(path.c_str(), F_OK) == 0 && ::rename(path.c_str(), prev.c_str()) != 0) {
    error = errno_text("cannot rename to " + prev + ":", path);
    ::unlink(tmp.c_str());
    return false;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    error = errno_text("cannot rename to " + path + ":", tmp);
    return false;
  }
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0 || ::fsync(dfd) != 0) {
    error = errno_text("cannot fsync the directory", dir);
    if (dfd >= 0) ::close(dfd);
    return false;
  }
  ::close(dfd);
  return true;
}

RetainLoad load_retain(const std::string& path) {
  RetainLoad out;
  for (const std::string& p : {path, path + ".prev"}) {
    std::ifstream f(p, std::ios::binary);
    if (!f) continue;
    out.any_file = true;
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    RetainImage img;
    std::string err;
    if (!decode_retain(bytes, img, err)) {
      out.problems.push_back(p + ": " + err);
      continue;
    }
    if (!out.image || img.generation > out.image->generation) {
      out.image = std::move(img);
      out.source = p;
    }
  }
  return out;
}

RetainReport apply_retain(const RetainPlan& plan, const RetainImage& img, Executor& ex) {
  RetainReport rep;
  rep.generation = img.generation;
  std::map<std::string, std::vector<const RetainEntry*>> by_path;
  for (const auto& e : img.entries) by_path[e.path].push_back(&e);
  auto xs = ex.state_reals_mut();
  auto xw = ex.state_words_mut();
  for (const auto& rb : plan.blocks()) {
    auto it = by_path.find(rb.path);
    if (it == by_path.end()) {
      rep.cold_started.push_back(rb.path);
      rep.messages.push_back("retain: block '" + rb.path + "' is not in the file: it starts from its initial state");
      continue;
    }
    const auto entries = std::move(it->second);
    by_path.erase(it);
    if (entries.front()->type != rb.type) {
      rep.dropped.push_back(rb.path);
      rep.cold_started.push_back(rb.path);
      rep.messages.push_back("retain: block '" + rb.path + "' was a " + entries.front()->type + " and is now a " + rb.type +
                             ": its saved state is dropped and it starts from its initial state");
      continue;
    }
    std::vector<StateElement> saved;
    for (const auto* e : entries) saved.push_back({e->element, static_cast<int>(e->size()), e->word, 0});
    if (!same_elements(saved, rb.elements)) {
      for (const auto* e : entries) {
        bool exists = false;
        for (const auto& el : rb.elements) exists = exists || el.name == e->element;
        if (!exists) rep.dropped.push_back(rb.path + "." + e->element);
      }
      rep.cold_started.push_back(rb.path);
      std::string have, had;
      for (const auto& el : rb.elements) have += (have.empty() ? "" : ", ") + el.name + "[" + std::to_string(el.size) + "]";
      for (const auto& el : saved) had += (had.empty() ? "" : ", ") + el.name + "[" + std::to_string(el.size) + "]";
      rep.messages.push_back("retain: block '" + rb.path + "' (" + rb.type + ") now keeps {" + have + "}, the file holds {" + had +
                             "}: it starts from its initial state");
      continue;
    }
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const auto& el = rb.elements[i];
      const auto* e = entries[i];
      if (el.word) std::copy(e->w.begin(), e->w.end(), xw.begin() + rb.w_offset + el.offset);
      else std::copy(e->x.begin(), e->x.end(), xs.begin() + rb.x_offset + el.offset);
    }
    rep.restored_blocks.push_back(rb.path);
  }
  for (const auto& [path, entries] : by_path) {
    rep.dropped.push_back(path);
    rep.messages.push_back("retain: the file holds block '" + path + "' (" + entries.front()->type +
                           "), which this diagram does not retain: dropped");
  }
  rep.restored = true;
  return rep;
}

std::string describe_retain(const RetainImage& img, const std::string& source) {
  std::ostringstream o;
  o << source << ": diagram '" << img.diagram << "', generation " << img.generation << ", captured after tick " << img.tick
    << ", identity 0x" << std::hex << img.diagram_id << std::dec << ", " << img.entries.size() << " entries\n";
  std::string last;
  for (const auto& e : img.entries) {
    if (e.path != last) o << "  " << e.path << " (" << e.type << ")\n";
    last = e.path;
    o << "    " << e.element << (e.word ? " [words]" : "") << " =";
    const std::size_t n = e.size();
    for (std::size_t i = 0; i < n && i < 16; ++i) {
      if (e.word) o << ' ' << e.w[i];
      else {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.17g", e.x[i]);
        o << ' ' << buf;
      }
    }
    if (n > 16) o << " ... (" << n << " values)";
    o << '\n';
  }
  return o.str();
}

}  // namespace plcrt
