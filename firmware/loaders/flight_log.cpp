// SPDX-License-Identifier: MIT
#include "firmware/loaders/flight_log.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#ifdef STRIDER_HAVE_ZLIB
#include <zlib.h>
#endif

namespace strider::firmware::flog {
namespace fs = std::filesystem;
namespace {

// ---- little-endian helpers (the format is little-endian; so are the robot PC and every target) ----
void Put16(std::uint8_t* p, std::uint16_t v) noexcept { std::memcpy(p, &v, 2); }
void Put32(std::uint8_t* p, std::uint32_t v) noexcept { std::memcpy(p, &v, 4); }
void Put64(std::uint8_t* p, std::uint64_t v) noexcept { std::memcpy(p, &v, 8); }
std::uint16_t Get16(const std::uint8_t* p) noexcept {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  return v;
}
std::uint32_t Get32(const std::uint8_t* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t Get64(const std::uint8_t* p) noexcept {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

struct CrcTable {
  std::array<std::uint32_t, 256> t{};
  CrcTable() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? (c >> 1) ^ 0xEDB88320U : (c >> 1);
      t[i] = c;
    }
  }
};
const CrcTable& Table() {
  static const CrcTable table;
  return table;
}

std::vector<std::string> Split(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ParseU64(const std::string& s, std::uint64_t* v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}
bool ParseI64(const std::string& s, long long* v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}
bool ParseDouble(const std::string& s, double* v) {
  if (s.empty() || s.size() > 64) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno == 0 && std::isfinite(*v);
}

std::uint64_t SegmentIndex(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  const auto dash = stem.rfind('-');
  std::uint64_t n = 0;
  if (dash == std::string::npos || !ParseU64(stem.substr(dash + 1), &n)) return ~std::uint64_t{0};
  return n;
}

}  // namespace

std::uint32_t Crc32(const void* data, std::size_t size, std::uint32_t crc) noexcept {
  const auto& t = Table().t;
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = t[(crc ^ p[i]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

bool HaveDeflate() noexcept {
#ifdef STRIDER_HAVE_ZLIB
  return true;
#else
  return false;
#endif
}

void PackHeader(const BlockHeader& h, std::uint32_t payload_crc, std::uint8_t out[kBlockHeaderSize]) noexcept {
  std::memset(out, 0, kBlockHeaderSize);
  std::memcpy(out, kMagic, 4);
  Put16(out + 4, static_cast<std::uint16_t>(h.type));
  Put16(out + 6, h.stream);
  out[8] = static_cast<std::uint8_t>(h.codec);
  out[9] = static_cast<std::uint8_t>(kVersion);
  Put32(out + 12, h.payload_size);
  Put32(out + 16, h.raw_size);
  Put32(out + 20, h.count);
  Put64(out + 24, h.seq);
  Put64(out + 32, h.first_cycle);
  Put32(out + 40, payload_crc);
  Put32(out + 44, Crc32(out, 44));
}

bool UnpackHeader(const std::uint8_t in[kBlockHeaderSize], BlockHeader* h, std::uint32_t* payload_crc) noexcept {
  if (std::memcmp(in, kMagic, 4) != 0) return false;
  if (Get32(in + 44) != Crc32(in, 44)) return false;
  const std::uint16_t type = Get16(in + 4);
  if (type < 1 || type > 3 || in[8] > 1 || in[9] != kVersion) return false;
  h->type = static_cast<BlockType>(type);
  h->stream = Get16(in + 6);
  h->codec = static_cast<Codec>(in[8]);
  h->payload_size = Get32(in + 12);
  h->raw_size = Get32(in + 16);
  h->count = Get32(in + 20);
  h->seq = Get64(in + 24);
  h->first_cycle = Get64(in + 32);
  *payload_crc = Get32(in + 40);
  return true;
}

// ---- Schema -------------------------------------------------------------------------------------------------

const char* ToString(FieldType t) noexcept {
  switch (t) {
    case FieldType::kU8: return "u8";
    case FieldType::kI8: return "i8";
    case FieldType::kU16: return "u16";
    case FieldType::kI16: return "i16";
    case FieldType::kU32: return "u32";
    case FieldType::kI32: return "i32";
    case FieldType::kU64: return "u64";
    case FieldType::kI64: return "i64";
    case FieldType::kF32: return "f32";
    case FieldType::kF64: return "f64";
    case FieldType::kChar: return "char";
  }
  return "?";
}

bool ParseFieldType(std::string_view s, FieldType* t) noexcept {
  static constexpr FieldType kAll[] = {FieldType::kU8,  FieldType::kI8,  FieldType::kU16, FieldType::kI16,
                                       FieldType::kU32, FieldType::kI32, FieldType::kU64, FieldType::kI64,
                                       FieldType::kF32, FieldType::kF64, FieldType::kChar};
  for (FieldType f : kAll)
    if (s == ToString(f)) {
      *t = f;
      return true;
    }
  return false;
}

std::size_t SizeOf(FieldType t) noexcept {
  switch (t) {
    case FieldType::kU8:
    case FieldType::kI8:
    case FieldType::kChar: return 1;
    case FieldType::kU16:
    case FieldType::kI16: return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32: return 4;
    case FieldType::kU64:
    case FieldType::kI64:
    case FieldType::kF64: return 8;
  }
  return 1;
}

const Field* StreamSchema::Find(std::string_view field) const noexcept {
  for (const Field& f : fields)
    if (f.name == field) return &f;
  return nullptr;
}

std::string Schema::Info(const std::string& key, const std::string& fallback) const {
  for (const auto& kv : info)
    if (kv.first == key) return kv.second;
  return fallback;
}

void Schema::SetInfo(const std::string& key, const std::string& value) {
  for (auto& kv : info)
    if (kv.first == key) {
      kv.second = value;
      return;
    }
  info.emplace_back(key, value);
}

const StreamSchema* Schema::Stream(std::uint16_t id) const noexcept {
  for (const StreamSchema& s : streams)
    if (s.id == id) return &s;
  return nullptr;
}

const StreamSchema* Schema::Stream(std::string_view name) const noexcept {
  for (const StreamSchema& s : streams)
    if (s.name == name) return &s;
  return nullptr;
}

std::string Schema::EnumName(const std::string& e, long long v) const {
  const auto it = enums.find(e);
  if (it != enums.end())
    for (const auto& p : it->second)
      if (p.first == v) return p.second;
  return std::to_string(v);
}

std::string Schema::Encode() const {
  std::ostringstream o;
  o << "SFL " << kVersion << "\n";
  for (const auto& kv : info) o << "info " << kv.first << " " << kv.second << "\n";
  for (const auto& l : labels) {
    o << "labels " << l.first;
    for (const auto& n : l.second) o << " " << n;
    o << "\n";
  }
  for (const auto& e : enums) {
    o << "enum " << e.first;
    for (const auto& p : e.second) o << " " << p.first << " " << p.second;
    o << "\n";
  }
  char scale[40];
  for (const StreamSchema& s : streams) {
    o << "stream " << s.id << " " << s.name << " " << s.record_size << " " << s.rate << "\n";
    for (const Field& f : s.fields) {
      std::snprintf(scale, sizeof scale, "%.17g", f.scale);
      o << "field " << s.id << " " << f.offset << " " << ToString(f.type) << " " << f.count << " " << f.name << " "
        << f.unit << " " << scale;
      if (!f.labels.empty()) o << " " << f.labels;
      o << "\n";
    }
  }
  return o.str();
}

bool Schema::Decode(std::string_view text, Schema* out, std::string* error) {
  Schema s;
  std::size_t line_no = 0, pos = 0;
  bool magic = false;
  auto fail = [&](const std::string& why) {
    *error = "header line " + std::to_string(line_no) + ": " + why;
    return false;
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::vector<std::string> tok = Split(line);
    if (tok.empty()) continue;
    if (!magic) {
      if (tok.size() != 2 || tok[0] != "SFL") return fail("not a Strider flight log header");
      long long v = 0;
      if (!ParseI64(tok[1], &v) || v != kVersion) return fail("unsupported version '" + tok[1] + "'");
      magic = true;
      continue;
    }
    if (tok[0] == "info") {
      if (tok.size() < 2) return fail("info without a key");
      const std::size_t k = line.find(tok[1]);
      std::string value;
      const std::size_t v0 = k + tok[1].size();
      if (v0 < line.size()) value = std::string(line.substr(v0 + 1));
      while (!value.empty() && (value.back() == '\r' || value.back() == ' ')) value.pop_back();
      s.info.emplace_back(tok[1], value);
    } else if (tok[0] == "labels") {
      if (tok.size() < 2) return fail("labels without a name");
      s.labels[tok[1]] = std::vector<std::string>(tok.begin() + 2, tok.end());
    } else if (tok[0] == "enum") {
      if (tok.size() < 2 || tok.size() % 2 != 0) return fail("enum needs a name and value/name pairs");
      auto& e = s.enums[tok[1]];
      for (std::size_t i = 2; i + 1 < tok.size(); i += 2) {
        long long v = 0;
        if (!ParseI64(tok[i], &v)) return fail("enum value '" + tok[i] + "'");
        e.emplace_back(v, tok[i + 1]);
      }
    } else if (tok[0] == "stream") {
      std::uint64_t id = 0, size = 0;
      if (tok.size() != 5 || !ParseU64(tok[1], &id) || id == 0 || id > 65535 || !ParseU64(tok[3], &size) ||
          size == 0 || size > 65536)
        return fail("stream needs: id (1..65535) name record_size (1..65536) rate");
      if (s.Stream(static_cast<std::uint16_t>(id)) != nullptr || s.Stream(tok[2]) != nullptr)
        return fail("stream " + tok[1] + " declared twice");
      StreamSchema st;
      st.id = static_cast<std::uint16_t>(id);
      st.name = tok[2];
      st.record_size = static_cast<std::uint32_t>(size);
      st.rate = tok[4];
      s.streams.push_back(st);
    } else if (tok[0] == "field") {
      std::uint64_t id = 0, offset = 0, count = 0;
      Field f;
      if ((tok.size() != 8 && tok.size() != 9) || !ParseU64(tok[1], &id) || !ParseU64(tok[2], &offset) ||
          !ParseFieldType(tok[3], &f.type) || !ParseU64(tok[4], &count) || count == 0 || count > 65536 ||
          !ParseDouble(tok[7], &f.scale))
        return fail("field needs: stream offset type count name unit scale [labels]");
      StreamSchema* st = nullptr;
      for (StreamSchema& c : s.streams)
        if (c.id == id) st = &c;
      if (st == nullptr) return fail("field of undeclared stream " + tok[1]);
      // (offset is checked alone first: offset + size could wrap around 2^64)
      if (offset > st->record_size || count * SizeOf(f.type) > st->record_size - offset)
        return fail("field " + tok[5] + " lies outside its record");
      if (st->Find(tok[5]) != nullptr) return fail("field " + tok[5] + " declared twice");
      f.offset = static_cast<std::uint32_t>(offset);
      f.count = static_cast<std::uint32_t>(count);
      f.name = tok[5];
      f.unit = tok[6];
      if (tok.size() == 9) f.labels = tok[8];
      st->fields.push_back(f);
    } else {
      return fail("unknown keyword '" + tok[0] + "'");
    }
  }
  if (!magic) {
    *error = "empty header";
    return false;
  }
  *out = std::move(s);
  return true;
}

double Value(const Field& f, const std::uint8_t* rec, std::uint32_t i) noexcept {
  const std::uint8_t* p = rec + f.offset + SizeOf(f.type) * i;
  double v = 0.0;
  switch (f.type) {
    case FieldType::kU8: v = p[0]; break;
    case FieldType::kI8: v = static_cast<std::int8_t>(p[0]); break;
    case FieldType::kU16: v = Get16(p); break;
    case FieldType::kI16: v = static_cast<std::int16_t>(Get16(p)); break;
    case FieldType::kU32: v = Get32(p); break;
    case FieldType::kI32: v = static_cast<std::int32_t>(Get32(p)); break;
    case FieldType::kU64: v = static_cast<double>(Get64(p)); break;
    case FieldType::kI64: v = static_cast<double>(static_cast<std::int64_t>(Get64(p))); break;
    case FieldType::kF32: {
      float x;
      std::memcpy(&x, p, 4);
      v = static_cast<double>(x);
      break;
    }
    case FieldType::kF64: std::memcpy(&v, p, 8); break;
    case FieldType::kChar: return 0.0;
  }
  return f.scale == 1.0 ? v : v * f.scale;
}

long long IntValue(const Field& f, const std::uint8_t* rec, std::uint32_t i) noexcept {
  const std::uint8_t* p = rec + f.offset + SizeOf(f.type) * i;
  switch (f.type) {
    case FieldType::kU8: return p[0];
    case FieldType::kI8: return static_cast<std::int8_t>(p[0]);
    case FieldType::kU16: return Get16(p);
    case FieldType::kI16: return static_cast<std::int16_t>(Get16(p));
    case FieldType::kU32: return Get32(p);
    case FieldType::kI32: return static_cast<std::int32_t>(Get32(p));
    case FieldType::kU64:
    case FieldType::kI64: return static_cast<long long>(Get64(p));
    case FieldType::kF32:
    case FieldType::kF64: {
      const double v = Value(f, rec, i);
      return std::isfinite(v) && std::fabs(v) < 9e18 ? static_cast<long long>(v) : 0;
    }
    case FieldType::kChar: return 0;
  }
  return 0;
}

std::string Text(const Field& f, const std::uint8_t* rec) {
  const char* p = reinterpret_cast<const char*>(rec + f.offset);
  std::size_t n = 0;
  while (n < f.count && p[n] != '\0') ++n;
  return std::string(p, n);
}

// ---- Encoding -----------------------------------------------------------------------------------------------

struct BlockEncoder::Z {
#ifdef STRIDER_HAVE_ZLIB
  z_stream s{};
  bool ok = false;
#endif
};

BlockEncoder::BlockEncoder(int deflate_level) : z_(std::make_unique<Z>()), level_(deflate_level) {
#ifdef STRIDER_HAVE_ZLIB
  z_->ok = deflateInit(&z_->s, level_) == Z_OK;
#endif
}

BlockEncoder::~BlockEncoder() {
#ifdef STRIDER_HAVE_ZLIB
  if (z_->ok) deflateEnd(&z_->s);
#endif
}

void BlockEncoder::Reserve(std::size_t max_raw) {
  work_.reserve(max_raw);
}

void BlockEncoder::Data(std::uint16_t stream, const std::uint8_t* records, std::size_t record_size,
                        std::uint32_t count, std::uint64_t seq, std::uint64_t first_cycle,
                        std::vector<std::uint8_t>* out) {
  const std::size_t raw = record_size * count;
  BlockHeader h;
  h.type = BlockType::kData;
  h.stream = stream;
  h.raw_size = static_cast<std::uint32_t>(raw);
  h.count = count;
  h.seq = seq;
  h.first_cycle = first_cycle;
  out->clear();
#ifdef STRIDER_HAVE_ZLIB
  if (z_->ok && raw > 0) {
    // XOR each record with the previous one (slowly changing values leave mostly zero bytes), then group byte j
    // of every record together (shuffle), then deflate.
    work_.resize(raw);
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint8_t* r = records + i * record_size;
      const std::uint8_t* prev = i > 0 ? r - record_size : nullptr;
      for (std::size_t j = 0; j < record_size; ++j)
        work_[j * count + i] = prev != nullptr ? static_cast<std::uint8_t>(r[j] ^ prev[j]) : r[j];
    }
    const uLong bound = deflateBound(&z_->s, static_cast<uLong>(raw));
    out->resize(kBlockHeaderSize + bound);
    deflateReset(&z_->s);
    z_->s.next_in = work_.data();
    z_->s.avail_in = static_cast<uInt>(raw);
    z_->s.next_out = out->data() + kBlockHeaderSize;
    z_->s.avail_out = static_cast<uInt>(bound);
    const int rc = deflate(&z_->s, Z_FINISH);
    const std::size_t packed = bound - z_->s.avail_out;
    if (rc == Z_STREAM_END && packed < raw) {
      out->resize(kBlockHeaderSize + packed);
      h.codec = Codec::kXorShuffleDeflate;
      h.payload_size = static_cast<std::uint32_t>(packed);
      PackHeader(h, Crc32(out->data() + kBlockHeaderSize, packed), out->data());
      return;
    }
  }
#endif
  out->resize(kBlockHeaderSize + raw);
  if (raw > 0) std::memcpy(out->data() + kBlockHeaderSize, records, raw);
  h.codec = Codec::kRaw;
  h.payload_size = static_cast<std::uint32_t>(raw);
  PackHeader(h, Crc32(out->data() + kBlockHeaderSize, raw), out->data());
}

void BlockEncoder::Text(BlockType type, std::string_view text, std::uint64_t seq, std::vector<std::uint8_t>* out) {
  BlockHeader h;
  h.type = type;
  h.codec = Codec::kRaw;
  h.payload_size = h.raw_size = static_cast<std::uint32_t>(text.size());
  h.seq = seq;
  out->assign(kBlockHeaderSize + text.size(), 0);
  std::memcpy(out->data() + kBlockHeaderSize, text.data(), text.size());
  PackHeader(h, Crc32(text.data(), text.size()), out->data());
}

// ---- Reading ------------------------------------------------------------------------------------------------

bool LogFile::Open(const std::string& path, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  path_ = path;
  if (!OpenBytes(ss.str(), error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

bool LogFile::OpenBytes(std::string bytes, std::string* error) {
  bytes_ = std::move(bytes);
  schema_ = Schema{};
  report_ = ScanReport{};
  blocks_.clear();
  Scan();
  if (!report_.has_header) {
    *error = "no valid header block (not a Strider flight log, or its first block is damaged)";
    return false;
  }
  return true;
}

void LogFile::Scan() {
  const auto* d = reinterpret_cast<const std::uint8_t*>(bytes_.data());
  const std::uint64_t size = bytes_.size();
  report_.bytes = size;
  std::uint64_t pos = 0;
  auto resync = [&](std::uint64_t from) {
    ++report_.resyncs;
    const char* begin = bytes_.data() + from;
    const char* end = bytes_.data() + size;
    const char* hit = std::search(begin, end, kMagic, kMagic + 4);
    report_.skipped_bytes += static_cast<std::uint64_t>(hit - (bytes_.data() + pos));
    pos = static_cast<std::uint64_t>(hit - bytes_.data());
  };
  while (pos + kBlockHeaderSize <= size) {
    BlockHeader h;
    std::uint32_t crc = 0;
    if (!UnpackHeader(d + pos, &h, &crc) || h.payload_size > kMaxPayload) {
      resync(pos + 1);
      continue;
    }
    if (pos + kBlockHeaderSize + h.payload_size > size) {  // the block was being written when the file ended
      report_.torn_tail_bytes = size - pos;
      report_.skipped_bytes += size - pos;
      pos = size;
      break;
    }
    const std::uint8_t* payload = d + pos + kBlockHeaderSize;
    const std::uint64_t next = pos + kBlockHeaderSize + h.payload_size;
    if (Crc32(payload, h.payload_size) != crc) {
      ++report_.bad_blocks;
      report_.skipped_bytes += next - pos;
      pos = next;
      continue;
    }
    ++report_.blocks;
    if (h.type == BlockType::kHeader) {
      if (!report_.has_header) {
        std::string err;
        Schema s;
        if (Schema::Decode(std::string_view(reinterpret_cast<const char*>(payload), h.payload_size), &s, &err)) {
          schema_ = std::move(s);
          report_.has_header = true;
        } else {
          ++report_.bad_blocks;
          --report_.blocks;
        }
      }
    } else if (h.type == BlockType::kEnd) {
      report_.clean_end = true;
      report_.end_text.assign(reinterpret_cast<const char*>(payload), h.payload_size);
    } else if (report_.has_header) {
      blocks_.push_back(BlockRef{h, pos});
    } else {
      ++report_.bad_blocks;  // data before any header cannot be decoded
      --report_.blocks;
    }
    pos = next;
  }
  if (pos < size) {  // fewer bytes than a block header are left
    report_.torn_tail_bytes = size - pos;
    report_.skipped_bytes += size - pos;
  }
}

bool LogFile::Decode(const BlockRef& b, std::vector<std::uint8_t>* out, std::string* error) const {
  const StreamSchema* st = schema_.Stream(b.h.stream);
  if (st == nullptr) {
    *error = "block of undeclared stream " + std::to_string(b.h.stream);
    return false;
  }
  const std::uint64_t expected = static_cast<std::uint64_t>(b.h.count) * st->record_size;
  if (b.h.count == 0 || expected != b.h.raw_size || expected > (64u << 20)) {
    *error = "block size does not match its stream's records";
    return false;
  }
  const auto* payload = reinterpret_cast<const std::uint8_t*>(bytes_.data()) + b.offset + kBlockHeaderSize;
  out->resize(expected);
  if (b.h.codec == Codec::kRaw) {
    if (b.h.payload_size != expected) {
      *error = "raw block size mismatch";
      return false;
    }
    std::memcpy(out->data(), payload, expected);
    return true;
  }
#ifdef STRIDER_HAVE_ZLIB
  std::vector<std::uint8_t> shuffled(expected);
  z_stream s{};
  if (inflateInit(&s) != Z_OK) {
    *error = "zlib";
    return false;
  }
  s.next_in = const_cast<std::uint8_t*>(payload);
  s.avail_in = b.h.payload_size;
  s.next_out = shuffled.data();
  s.avail_out = static_cast<uInt>(expected);
  const int rc = inflate(&s, Z_FINISH);
  const bool ok = rc == Z_STREAM_END && s.avail_out == 0 && s.avail_in == 0;
  inflateEnd(&s);
  if (!ok) {
    *error = "block does not inflate to its declared size";
    return false;
  }
  const std::size_t rs = st->record_size, n = b.h.count;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* r = out->data() + i * rs;
    for (std::size_t j = 0; j < rs; ++j) r[j] = shuffled[j * n + i];
    if (i > 0) {
      const std::uint8_t* prev = r - rs;  // (r[j - rs] would wrap j - rs around: UB in the pointer sum)
      for (std::size_t j = 0; j < rs; ++j) r[j] = static_cast<std::uint8_t>(r[j] ^ prev[j]);
    }
  }
  return true;
#else
  *error = "this build has no zlib (codec 1)";
  return false;
#endif
}

bool RunFiles::Find(const std::string& path, RunFiles* out, std::string* error) {
  RunFiles r;
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_regular_file(p, ec)) {
    r.dir = p.parent_path().string();
    r.log.push_back(path);
    *out = r;
    return true;
  }
  if (!fs::is_directory(p, ec)) {
    *error = path + ": no such file or directory";
    return false;
  }
  std::vector<std::string> log, full, other;
  for (const auto& e : fs::directory_iterator(p, ec)) {
    if (!e.is_regular_file(ec) || e.path().extension() != ".sfl") continue;
    const std::string name = e.path().filename().string();
    if (name.rfind("log-", 0) == 0) log.push_back(e.path().string());
    else if (name.rfind("full-", 0) == 0 || name.rfind("fault-", 0) == 0) full.push_back(e.path().string());
    else other.push_back(e.path().string());
  }
  if (log.empty() && full.empty() && other.empty()) {
    // A log root: its `latest` run, else the newest run directory.
    if (fs::exists(p / "latest", ec)) return Find((p / "latest").string(), out, error);
    std::vector<std::string> runs;
    for (const auto& e : fs::directory_iterator(p, ec))
      if (e.is_directory(ec) && e.path().filename().string().rfind("run-", 0) == 0) runs.push_back(e.path().string());
    std::sort(runs.begin(), runs.end());
    for (auto it = runs.rbegin(); it != runs.rend(); ++it) {
      RunFiles sub;
      std::string err;
      if (Find(*it, &sub, &err) && (!sub.log.empty() || !sub.full.empty())) {
        *out = sub;
        return true;
      }
    }
    *error = path + ": no flight log (*.sfl) here, nor a run directory with one";
    return false;
  }
  auto by_index = [](const std::string& a, const std::string& b) {
    const std::uint64_t ia = SegmentIndex(a), ib = SegmentIndex(b);
    return ia != ib ? ia < ib : a < b;
  };
  std::sort(log.begin(), log.end(), by_index);
  std::sort(full.begin(), full.end(), by_index);
  std::sort(other.begin(), other.end());
  r.dir = p.string();
  r.log = log;
  r.log.insert(r.log.end(), other.begin(), other.end());
  r.full = full;
  *out = r;
  return true;
}

StreamCursor::StreamCursor(const RunFiles& run, std::string stream) : stream_(std::move(stream)) {
  tiers_[0].files = run.log;
  tiers_[1].files = run.full;
}

bool StreamCursor::Advance(Tier* t) {
  t->has = false;
  for (;;) {
    if (t->index + 1 < t->count) {
      ++t->index;
    } else {
      // Next block of the stream in the open file, else the next file.
      t->index = 0;
      t->count = 0;
      while (t->count == 0) {
        if (!t->open) {
          if (t->file >= t->files.size()) return false;
          t->open = std::make_shared<LogFile>();
          std::string err;
          if (!t->open->Open(t->files[t->file], &err)) {
            ++bad_;
            t->open.reset();
            ++t->file;
            continue;
          }
          t->block = 0;
          t->schema = t->open->schema().Stream(stream_);
          if (t->schema == nullptr || t->schema->Find("cycle") == nullptr) {  // not in this file
            t->open.reset();
            ++t->file;
            continue;
          }
        }
        const auto& blocks = t->open->blocks();
        while (t->block < blocks.size() && blocks[t->block].h.stream != t->schema->id) ++t->block;
        if (t->block >= blocks.size()) {
          t->open.reset();
          ++t->file;
          continue;
        }
        std::string err;
        if (!t->open->Decode(blocks[t->block], &t->buf, &err)) {
          ++bad_;
          ++t->block;
          continue;
        }
        t->count = blocks[t->block].h.count;
        t->size = t->schema->record_size;
        ++t->block;
      }
    }
    const Field* c = t->schema->Find("cycle");
    t->cycle = static_cast<std::uint64_t>(IntValue(*c, t->buf.data() + std::size_t{t->index} * t->size));
    t->has = true;
    return true;
  }
}

bool StreamCursor::Next(const std::uint8_t** rec, std::uint64_t* cycle) {
  if (!started_) {
    started_ = true;
    Advance(&tiers_[0]);
    Advance(&tiers_[1]);
  }
  Tier* a = &tiers_[0];
  Tier* b = &tiers_[1];
  Tier* pick = nullptr;
  bool both = false;
  if (a->has && b->has) {
    if (a->cycle < b->cycle) {
      pick = a;
    } else if (b->cycle < a->cycle) {
      pick = b;
    } else {
      pick = a;
      // The same tick in both tiers: identical records are given once (a tick's records are the same in both).
      both = a->size == b->size &&
             std::memcmp(a->buf.data() + std::size_t{a->index} * a->size,
                         b->buf.data() + std::size_t{b->index} * b->size, a->size) == 0;
    }
  } else if (a->has) {
    pick = a;
  } else if (b->has) {
    pick = b;
  } else {
    return false;
  }
  current_.assign(pick->buf.begin() + static_cast<long>(std::size_t{pick->index} * pick->size),
                  pick->buf.begin() + static_cast<long>(std::size_t{pick->index + 1} * pick->size));
  schema_ = pick->schema;
  file_ = pick->open;  // advancing may close the tier's file: this keeps the schema alive
  *cycle = pick->cycle;
  last_cycle_ = pick->cycle;
  *rec = current_.data();
  Advance(pick);
  if (both) Advance(b);
  return true;
}

bool ReadRunInfo(const RunFiles& run, RunInfo* out, std::string* error) {
  RunInfo info;
  bool have_schema = false;
  auto add = [&](const std::string& path, const char* tier) {
    RunInfo::File f;
    f.path = path;
    f.tier = tier;
    LogFile lf;
    std::string err;
    if (!lf.Open(path, &err)) {
      f.report.bytes = static_cast<std::uint64_t>(fs::file_size(path));
      info.files.push_back(f);
      return;
    }
    if (!have_schema) {
      info.schema = lf.schema();
      have_schema = true;
    }
    f.report = lf.report();
    bool first = true;
    for (const BlockRef& b : lf.blocks()) {
      const StreamSchema* st = lf.schema().Stream(b.h.stream);
      const std::string name = st != nullptr ? st->name : std::to_string(b.h.stream);
      f.records[name] += b.h.count;
      f.stored[name] += kBlockHeaderSize + b.h.payload_size;
      if (first || b.h.first_cycle < f.first_cycle) f.first_cycle = b.h.first_cycle;
      first = false;
      f.last_cycle = std::max(f.last_cycle, b.h.first_cycle);
    }
    info.files.push_back(f);
  };
  for (const auto& p : run.log) add(p, "log");
  for (const auto& p : run.full) add(p, "full");
  if (!have_schema) {
    *error = run.dir + ": no readable flight log file";
    return false;
  }
  *out = std::move(info);
  return true;
}

// ---- CSV ----------------------------------------------------------------------------------------------------

const std::vector<std::string>& LegacyLogColumns() {
  static const std::vector<std::string> cols = {
      "t", "cycle", "mode", "faults", "est_x", "est_y", "est_z", "roll", "pitch", "yaw", "com_x", "com_y", "com_z",
      "com_ref_x", "com_ref_y", "com_ref_z", "lfoot_x", "lfoot_y", "lfoot_z", "rfoot_x", "rfoot_y", "rfoot_z",
      "stance_l", "stance_r", "lfoot_ref_x", "lfoot_ref_y", "lfoot_ref_z", "rfoot_ref_x", "rfoot_ref_y",
      "rfoot_ref_z", "fz_l", "fz_r", "mpc_seq", "mpc_age", "plan_seq", "mpc_solved", "mpc_iterations",
      "planner_ran", "planner_iterations", "planner_clearance", "planner_safe", "wbc_iterations", "wbc_status",
      "true_x", "true_y", "true_z", "true_com_x", "true_com_y", "true_com_z", "true_lfoot_x", "true_lfoot_y",
      "true_lfoot_z", "true_rfoot_x", "true_rfoot_y", "true_rfoot_z", "clearance", "obstacles", "o0_x", "o0_y",
      "o0_z", "o1_x", "o1_y", "o1_z"};
  return cols;
}

const std::vector<std::string>& LegacyTimingColumns() {
  static const std::vector<std::string> cols = {"t", "cycle", "tick_us", "wbc_us", "planner_us", "mpc_solve_ms"};
  return cols;
}

namespace {

void Num(std::string* line, const Field* f, const std::uint8_t* rec, std::uint32_t i, bool legacy_t = false) {
  char buf[48];
  if (f == nullptr || rec == nullptr) {
    *line += "0";
    return;
  }
  switch (f->type) {
    case FieldType::kF32:
      std::snprintf(buf, sizeof buf, "%.7g", Value(*f, rec, i));
      break;
    case FieldType::kF64:
      std::snprintf(buf, sizeof buf, legacy_t ? "%.6f" : "%.9g", Value(*f, rec, i));
      break;
    case FieldType::kU64:
      std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(IntValue(*f, rec, i)));
      break;
    case FieldType::kChar: {
      std::string t = Text(*f, rec);
      std::replace(t.begin(), t.end(), '"', '\'');
      *line += "\"" + t + "\"";
      return;
    }
    default:
      if (f->scale != 1.0) std::snprintf(buf, sizeof buf, "%.7g", Value(*f, rec, i));
      else std::snprintf(buf, sizeof buf, "%lld", IntValue(*f, rec, i));
      break;
  }
  *line += buf;
}

double RateHz(const Schema* s) {
  double r = 0.0;
  if (s == nullptr || !ParseDouble(s->Info("rate_hz", "1000"), &r) || r <= 0.0) return 1000.0;
  return r;
}

/// Sample-and-hold follower of a second stream by cycle: the last record at or before a cycle (exact: only the
/// record at that cycle).
class Follower {
 public:
  Follower(const RunFiles& run, const char* stream, bool exact) : c_(run, stream), exact_(exact) {}
  const std::uint8_t* At(std::uint64_t cycle) {
    if (!started_) {
      started_ = true;
      have_next_ = c_.Next(&next_, &next_cycle_);
      if (have_next_) Keep();
    }
    while (have_next_ && next_cycle_ <= cycle) {
      held_.assign(next_, next_ + c_.schema()->record_size);
      held_cycle_ = next_cycle_;
      held_file_ = c_.file();
      held_schema_ = c_.schema();
      have_held_ = true;
      have_next_ = c_.Next(&next_, &next_cycle_);
    }
    if (!have_held_) return nullptr;
    if (exact_ && held_cycle_ != cycle) return nullptr;
    return held_.data();
  }
  const StreamSchema& schema() const { return *held_schema_; }

 private:
  void Keep() {}
  StreamCursor c_;
  bool exact_;
  bool started_ = false, have_next_ = false, have_held_ = false;
  const std::uint8_t* next_ = nullptr;
  std::uint64_t next_cycle_ = 0, held_cycle_ = 0;
  std::vector<std::uint8_t> held_;
  std::shared_ptr<const LogFile> held_file_;
  const StreamSchema* held_schema_ = nullptr;
};

bool Emit(std::FILE* out, const std::string& line) {
  return std::fwrite(line.data(), 1, line.size(), out) == line.size();
}

std::string ColumnNames(const StreamSchema& s, const Schema& file) {
  std::string h;
  for (const Field& f : s.fields) {
    const std::uint32_t n = f.type == FieldType::kChar ? 1 : f.count;
    const auto lab = file.labels.find(f.labels);
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!h.empty()) h += ",";
      h += f.name;
      if (n > 1)
        h += "_" + (lab != file.labels.end() && i < lab->second.size() ? lab->second[i] : std::to_string(i));
    }
  }
  return h;
}

}  // namespace

long long WriteCsv(const RunFiles& run, const CsvOptions& opt, std::FILE* out, std::string* error) {
  long long rows = 0;
  const std::uint8_t* rec = nullptr;
  std::uint64_t cycle = 0;
  std::string line;
  line.reserve(2048);
  auto write_failed = [&]() {
    *error = std::string("cannot write the CSV: ") + std::strerror(errno);
    return -1LL;
  };
  if (opt.view == "log") {
    StreamCursor state(run, "state");
    Follower truth(run, "truth", true);
    Follower obstacles(run, "obstacles", false);
    line.clear();
    for (const auto& c : LegacyLogColumns()) line += (line.empty() ? "" : ",") + c;
    line += "\n";
    if (!Emit(out, line)) return write_failed();
    while (state.Next(&rec, &cycle)) {
      const double t = static_cast<double>(cycle) / RateHz(state.file_schema());
      if (t < opt.from_s - 1e-9) continue;
      if (t > opt.to_s + 1e-9) break;
      const StreamSchema& s = *state.schema();
      const std::uint8_t* tr = truth.At(cycle);
      const std::uint8_t* ob = obstacles.At(cycle);
      line.clear();
      static const std::vector<std::string> kTruth = {"true_x", "true_y", "true_z", "true_com_x", "true_com_y",
                                                      "true_com_z", "true_lfoot_x", "true_lfoot_y", "true_lfoot_z",
                                                      "true_rfoot_x", "true_rfoot_y", "true_rfoot_z", "clearance"};
      for (const auto& c : LegacyLogColumns()) {
        if (!line.empty()) line += ",";
        if (c.rfind("true_", 0) == 0 || c == "clearance") {
          Num(&line, tr ? truth.schema().Find(c) : nullptr, tr, 0);
        } else if (c == "obstacles" || (c.size() == 4 && c[0] == 'o' && c[2] == '_')) {
          // Sim: the world's obstacles (truth stream); robot: the obstacle set the controller received.
          const bool from_truth = tr != nullptr && truth.schema().Find("obstacles") != nullptr;
          const StreamSchema* os = from_truth ? &truth.schema() : (ob ? &obstacles.schema() : nullptr);
          const std::uint8_t* orec = from_truth ? tr : ob;
          if (c == "obstacles") {
            Num(&line, os ? os->Find(from_truth ? "obstacles" : "count") : nullptr, orec, 0);
          } else {
            const std::uint32_t i = static_cast<std::uint32_t>(c[1] - '0');
            const Field* f = os ? os->Find(from_truth ? c : std::string("p") + c[3]) : nullptr;
            const Field* n = os ? os->Find(from_truth ? "obstacles" : "count") : nullptr;
            const bool present = f != nullptr && n != nullptr && IntValue(*n, orec) > static_cast<long long>(i) &&
                                 (from_truth || i < f->count);
            Num(&line, present ? f : nullptr, orec, from_truth ? 0 : i);
          }
        } else {
          Num(&line, s.Find(c), rec, 0, c == "t");
        }
      }
      (void)kTruth;
      line += "\n";
      if (!Emit(out, line)) return write_failed();
      ++rows;
    }
    return rows;
  }
  if (opt.view == "timing") {
    StreamCursor timing(run, "timing");
    line = "t,cycle,tick_us,wbc_us,planner_us,mpc_solve_ms\n";
    if (!Emit(out, line)) return write_failed();
    char buf[64];
    while (timing.Next(&rec, &cycle)) {
      const double t = static_cast<double>(cycle) / RateHz(timing.file_schema());
      if (t < opt.from_s - 1e-9) continue;
      if (t > opt.to_s + 1e-9) break;
      const StreamSchema& s = *timing.schema();
      std::snprintf(buf, sizeof buf, "%.6f,%llu", t, static_cast<unsigned long long>(cycle));
      line = buf;
      for (const char* k : {"tick_us", "wbc_us", "planner_us", "mpc_solve_ms"}) {
        const Field* f = s.Find(k);
        std::snprintf(buf, sizeof buf, ",%.3f", f != nullptr ? Value(*f, rec) : 0.0);
        line += buf;
      }
      line += "\n";
      if (!Emit(out, line)) return write_failed();
      ++rows;
    }
    return rows;
  }
  // Any stream: t, then every field (arrays expanded, named by their label set).
  StreamCursor c(run, opt.view);
  bool header = false;
  char buf[48];
  while (c.Next(&rec, &cycle)) {
    const StreamSchema& s = *c.schema();
    const double t = static_cast<double>(cycle) / RateHz(c.file_schema());
    if (!header) {
      line = (s.Find("t") ? "" : "t,") + ColumnNames(s, *c.file_schema()) + "\n";
      if (!Emit(out, line)) return write_failed();
      header = true;
    }
    if (t < opt.from_s - 1e-9) continue;
    if (t > opt.to_s + 1e-9) break;
    line.clear();
    if (!s.Find("t")) {
      std::snprintf(buf, sizeof buf, "%.6f", t);
      line = buf;
    }
    for (const Field& f : s.fields) {
      const std::uint32_t n = f.type == FieldType::kChar ? 1 : f.count;
      for (std::uint32_t i = 0; i < n; ++i) {
        if (!line.empty()) line += ",";
        Num(&line, &f, rec, i, f.name == "t");
      }
    }
    line += "\n";
    if (!Emit(out, line)) return write_failed();
    ++rows;
  }
  if (!header) {
    // No record: still a header when the stream is declared, else an error naming the streams.
    LogFile lf;
    std::string err;
    const std::string first = !run.log.empty() ? run.log.front() : (!run.full.empty() ? run.full.front() : "");
    if (!first.empty() && lf.Open(first, &err)) {
      if (const StreamSchema* s = lf.schema().Stream(opt.view)) {
        line = (s->Find("t") ? "" : "t,") + ColumnNames(*s, lf.schema()) + "\n";
        if (!Emit(out, line)) return write_failed();
        return 0;
      }
      std::string names;
      for (const auto& s : lf.schema().streams) names += " " + s.name;
      *error = "no stream '" + opt.view + "' (views: log timing; streams:" + names + ")";
      return -1;
    }
    *error = "no readable log file";
    return -1;
  }
  return rows;
}

long long Cut(const RunFiles& run, double from_s, double to_s, const std::string& out_path, std::string* error) {
  RunInfo info;
  if (!ReadRunInfo(run, &info, error)) return -1;
  Schema schema = info.schema;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6f", from_s);
  schema.SetInfo("cut_from_s", buf);
  std::snprintf(buf, sizeof buf, "%.6f", to_s);
  schema.SetInfo("cut_to_s", buf);
  schema.SetInfo("tier", "cut");
  std::FILE* f = std::fopen(out_path.c_str(), "wb");
  if (f == nullptr) {
    *error = out_path + ": " + std::strerror(errno);
    return -1;
  }
  std::vector<std::uint8_t> block;
  std::uint64_t seq = 0;
  BlockEncoder::Text(BlockType::kHeader, schema.Encode(), seq++, &block);
  bool ok = std::fwrite(block.data(), 1, block.size(), f) == block.size();
  BlockEncoder enc;
  long long total = 0;
  const double rate = RateHz(&schema);
  for (const StreamSchema& s : schema.streams) {
    StreamCursor c(run, s.name);
    std::vector<std::uint8_t> pending;
    std::uint32_t count = 0;
    std::uint64_t first = 0, cycle = 0;
    const std::uint8_t* rec = nullptr;
    auto flush = [&]() {
      if (count == 0) return;
      enc.Data(s.id, pending.data(), s.record_size, count, seq++, first, &block);
      ok = ok && std::fwrite(block.data(), 1, block.size(), f) == block.size();
      pending.clear();
      count = 0;
    };
    while (c.Next(&rec, &cycle)) {
      const double t = static_cast<double>(cycle) / rate;
      if (t < from_s - 1e-9) continue;
      if (t > to_s + 1e-9) break;
      if (c.schema()->record_size != s.record_size) continue;  // a file of another layout
      if (count == 0) first = cycle;
      pending.insert(pending.end(), rec, rec + s.record_size);
      ++count;
      ++total;
      if (pending.size() >= (64u << 10)) flush();
    }
    flush();
  }
  BlockEncoder::Text(BlockType::kEnd, "cut", seq++, &block);
  ok = ok && std::fwrite(block.data(), 1, block.size(), f) == block.size();
  ok = std::fclose(f) == 0 && ok;
  if (!ok) {
    *error = out_path + ": write failed";
    return -1;
  }
  return total;
}

long long WriteEvents(const RunFiles& run, std::FILE* out, std::string* error) {
  StreamCursor c(run, "events");
  const std::uint8_t* rec = nullptr;
  std::uint64_t cycle = 0;
  long long n = 0;
  while (c.Next(&rec, &cycle)) {
    const StreamSchema& s = *c.schema();
    const Schema& file = *c.file_schema();
    const Field* kind = s.Find("kind");
    const Field* code = s.Find("code");
    const Field* index = s.Find("index");
    const Field* value = s.Find("value");
    const Field* value2 = s.Find("value2");
    const Field* text = s.Find("text");
    const double t = static_cast<double>(cycle) / RateHz(&file);
    const std::string kname = kind ? file.EnumName("event_kind", IntValue(*kind, rec)) : "?";
    const std::string cname = code ? file.EnumName("code." + kname, IntValue(*code, rec)) : "?";
    std::fprintf(out, "%12.3f %10llu %-18s %-24s index=%lld value=%.9g value2=%.9g%s%s\n", t,
                 static_cast<unsigned long long>(cycle), kname.c_str(), cname.c_str(),
                 index ? IntValue(*index, rec) : -1LL, value ? Value(*value, rec) : 0.0,
                 value2 ? Value(*value2, rec) : 0.0, text ? " " : "", text ? Text(*text, rec).c_str() : "");
    ++n;
  }
  if (std::ferror(out)) {
    *error = "write failed";
    return -1;
  }
  return n;
}

}  // namespace strider::firmware::flog
