// SPDX-License-Identifier: MIT
// The Strider flight log format (SFL, version 1): what the writer (firmware/runtime/flight_recorder) and every
// reader (strider-log, strider-sim's log.csv, tools/log/strider_log.py, the fuzz target) share. Pure std code (+
// zlib when the build has it). Specification: tools/log/README.md (The format).
//
// A log file is a sequence of blocks. Every block has a 48-byte header (magic "SFLB", type, stream, codec, sizes,
// record count, sequence number, first cycle, CRC-32 of the payload, CRC-32 of the header) and a payload. The
// first block of a file is the header block: a text schema (info key/values, label sets, enums, and for every
// stream its fixed record size and its fields: offset, type, count, name, unit, scale). Data blocks hold `count`
// fixed-size records of one stream; codec 1 stores them XOR-delta'd record to record, byte-shuffled and deflated.
// An end block (text) marks a clean close. A reader validates each block by its CRCs and resynchronises on the
// magic after a bad one, so a torn tail (kill -9, power loss) or a corrupt block loses only that block.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace strider::firmware::flog {

inline constexpr char kMagic[4] = {'S', 'F', 'L', 'B'};
inline constexpr int kVersion = 1;
inline constexpr std::size_t kBlockHeaderSize = 48;
inline constexpr std::uint32_t kMaxPayload = 8u << 20;  ///< a reader rejects larger blocks [bytes]

enum class BlockType : std::uint16_t { kHeader = 1, kData = 2, kEnd = 3 };
enum class Codec : std::uint8_t { kRaw = 0, kXorShuffleDeflate = 1 };

/// CRC-32 (IEEE 802.3, the polynomial of zlib, gzip and PNG: Python's zlib.crc32), the checksum of every block.
std::uint32_t Crc32(const void* data, std::size_t size, std::uint32_t crc = 0) noexcept;
/// True when this build can write and read codec 1 (zlib).
bool HaveDeflate() noexcept;

struct BlockHeader {
  BlockType type = BlockType::kData;
  std::uint16_t stream = 0;
  Codec codec = Codec::kRaw;
  std::uint32_t payload_size = 0;  ///< stored bytes after the header
  std::uint32_t raw_size = 0;      ///< decoded bytes (count * record size for data)
  std::uint32_t count = 0;         ///< records
  std::uint64_t seq = 0;           ///< block number in its file (0: the header block)
  std::uint64_t first_cycle = 0;   ///< cycle of the first record (data)
};
/// Serialises `h` with the payload CRC into 48 bytes (computes the header CRC).
void PackHeader(const BlockHeader& h, std::uint32_t payload_crc, std::uint8_t out[kBlockHeaderSize]) noexcept;
/// Parses 48 bytes: false when the magic or the header CRC is wrong.
bool UnpackHeader(const std::uint8_t in[kBlockHeaderSize], BlockHeader* h, std::uint32_t* payload_crc) noexcept;

// ---- Schema -------------------------------------------------------------------------------------------------

enum class FieldType : std::uint8_t { kU8, kI8, kU16, kI16, kU32, kI32, kU64, kI64, kF32, kF64, kChar };
const char* ToString(FieldType t) noexcept;
bool ParseFieldType(std::string_view s, FieldType* t) noexcept;
std::size_t SizeOf(FieldType t) noexcept;

struct Field {
  std::string name;
  FieldType type = FieldType::kF32;
  std::uint32_t count = 1;   ///< array length (kChar: string capacity)
  std::uint32_t offset = 0;  ///< in the record [bytes]
  std::string unit = "-";
  double scale = 1.0;        ///< value = stored * scale
  std::string labels;        ///< label set naming the elements of an array ("" = indices)
};

struct StreamSchema {
  std::uint16_t id = 0;
  std::string name;
  std::uint32_t record_size = 0;
  std::string rate;  ///< "tick" (every logged tick), "change", "event"
  std::vector<Field> fields;
  const Field* Find(std::string_view field) const noexcept;
};

struct Schema {
  std::vector<std::pair<std::string, std::string>> info;  ///< in order
  std::map<std::string, std::vector<std::string>> labels;
  std::map<std::string, std::vector<std::pair<long long, std::string>>> enums;
  std::vector<StreamSchema> streams;

  std::string Info(const std::string& key, const std::string& fallback = "") const;
  void SetInfo(const std::string& key, const std::string& value);
  const StreamSchema* Stream(std::uint16_t id) const noexcept;
  const StreamSchema* Stream(std::string_view name) const noexcept;
  std::string EnumName(const std::string& e, long long v) const;
  /// The header block's text. Throws nothing; values must not contain newlines.
  std::string Encode() const;
  /// Parses a header block's text; false with `error` on anything malformed (every field inside its record).
  static bool Decode(std::string_view text, Schema* out, std::string* error);
};

/// Builds a StreamSchema from a C++ record type: Add(&Rec::field, "name", "unit") in any order.
template <typename Rec>
class StreamBuilder {
 public:
  StreamBuilder(std::uint16_t id, std::string name, std::string rate) {
    s_.id = id;
    s_.name = std::move(name);
    s_.rate = std::move(rate);
    s_.record_size = static_cast<std::uint32_t>(sizeof(Rec));
  }
  template <typename M>
  StreamBuilder& Add(M Rec::*member, const std::string& name, const std::string& unit = "-", double scale = 1.0,
                     const std::string& labels = "") {
    static_assert(std::is_trivially_copyable_v<Rec>, "records are copied as bytes");
    const Rec r{};
    Field f;
    f.name = name;
    f.offset = static_cast<std::uint32_t>(reinterpret_cast<const unsigned char*>(&(r.*member)) -
                                          reinterpret_cast<const unsigned char*>(&r));
    f.unit = unit;
    f.scale = scale;
    f.labels = labels;
    Describe<M>(&f);
    s_.fields.push_back(f);
    return *this;
  }
  StreamSchema Build() const { return s_; }

 private:
  template <typename T>
  struct Elem {
    using type = T;
    static constexpr std::uint32_t n = 1;
  };
  template <typename T, std::size_t N>
  struct Elem<T[N]> {
    using type = T;
    static constexpr std::uint32_t n = N;
  };
  template <typename M>
  static void Describe(Field* f) {
    using T = typename Elem<M>::type;
    f->count = Elem<M>::n;
    if constexpr (std::is_same_v<T, char>) f->type = FieldType::kChar;
    else if constexpr (std::is_same_v<T, std::uint8_t>) f->type = FieldType::kU8;
    else if constexpr (std::is_same_v<T, std::int8_t>) f->type = FieldType::kI8;
    else if constexpr (std::is_same_v<T, std::uint16_t>) f->type = FieldType::kU16;
    else if constexpr (std::is_same_v<T, std::int16_t>) f->type = FieldType::kI16;
    else if constexpr (std::is_same_v<T, std::uint32_t>) f->type = FieldType::kU32;
    else if constexpr (std::is_same_v<T, std::int32_t>) f->type = FieldType::kI32;
    else if constexpr (std::is_same_v<T, std::uint64_t>) f->type = FieldType::kU64;
    else if constexpr (std::is_same_v<T, std::int64_t>) f->type = FieldType::kI64;
    else if constexpr (std::is_same_v<T, float>) f->type = FieldType::kF32;
    else if constexpr (std::is_same_v<T, double>) f->type = FieldType::kF64;
    else static_assert(sizeof(T) == 0, "unsupported field type");
  }
  StreamSchema s_;
};

/// Element `i` of field `f` of the record at `rec`, scaled, as a double (kChar: 0).
double Value(const Field& f, const std::uint8_t* rec, std::uint32_t i = 0) noexcept;
/// Element `i` as an unscaled integer (integer types; floats truncated).
long long IntValue(const Field& f, const std::uint8_t* rec, std::uint32_t i = 0) noexcept;
/// A kChar field as text (up to its first NUL).
std::string Text(const Field& f, const std::uint8_t* rec);

// ---- Encoding -----------------------------------------------------------------------------------------------

/// Encodes blocks. Buffers are reserved once (Reserve) so that steady-state encoding does not allocate.
class BlockEncoder {
 public:
  explicit BlockEncoder(int deflate_level = 3);
  ~BlockEncoder();
  BlockEncoder(const BlockEncoder&) = delete;
  BlockEncoder& operator=(const BlockEncoder&) = delete;
  /// Sizes the work buffers for data blocks of up to `max_raw` bytes.
  void Reserve(std::size_t max_raw);
  /// A data block of `count` records of `record_size` bytes: header + payload, in `out` (replaced). Codec 1 when
  /// the build has zlib, else raw.
  void Data(std::uint16_t stream, const std::uint8_t* records, std::size_t record_size, std::uint32_t count,
            std::uint64_t seq, std::uint64_t first_cycle, std::vector<std::uint8_t>* out);
  /// A header (schema text) or end (free text) block, raw.
  static void Text(BlockType type, std::string_view text, std::uint64_t seq, std::vector<std::uint8_t>* out);

 private:
  struct Z;
  std::unique_ptr<Z> z_;
  int level_;
  std::vector<std::uint8_t> work_;
};

// ---- Reading ------------------------------------------------------------------------------------------------

struct BlockRef {
  BlockHeader h;
  std::uint64_t offset = 0;  ///< of the block header in the file
};

struct ScanReport {
  std::uint64_t bytes = 0;            ///< file size
  std::uint64_t blocks = 0;           ///< valid blocks (header and end included)
  std::uint64_t bad_blocks = 0;       ///< header intact, payload CRC or decoding wrong (skipped)
  std::uint64_t resyncs = 0;          ///< times the reader searched for the next magic
  std::uint64_t skipped_bytes = 0;    ///< bytes not in any valid block (torn tail included)
  std::uint64_t torn_tail_bytes = 0;  ///< an incomplete block at the end of the file
  bool has_header = false;
  bool clean_end = false;             ///< an end block was found
  std::string end_text;
};

/// One log file in memory: its schema and the index of its valid blocks.
class LogFile {
 public:
  /// Reads and indexes `path`. False with `error` when the file cannot be read or has no valid header block;
  /// damaged blocks after the header are counted in report(), not errors.
  bool Open(const std::string& path, std::string* error);
  /// Same from bytes in memory (the fuzz target).
  bool OpenBytes(std::string bytes, std::string* error);

  const std::string& path() const noexcept { return path_; }
  const Schema& schema() const noexcept { return schema_; }
  const ScanReport& report() const noexcept { return report_; }
  /// Valid data blocks, in file order.
  const std::vector<BlockRef>& blocks() const noexcept { return blocks_; }
  /// Decodes a data block's records into `out` (count * record size bytes). False (counted by the caller) when
  /// the block does not decode to its declared size or its stream is not in the schema.
  bool Decode(const BlockRef& b, std::vector<std::uint8_t>* out, std::string* error) const;

 private:
  void Scan();
  std::string path_, bytes_;
  Schema schema_;
  ScanReport report_;
  std::vector<BlockRef> blocks_;
};

/// The log files of one run directory, in write order: `log` (the whole run, decimated) and `full` (full rate:
/// the flight recorder's windows, fault-*.sfl and full-*.sfl). A single .sfl path is a run of one file.
struct RunFiles {
  std::string dir;
  std::vector<std::string> log;
  std::vector<std::string> full;
  /// `path`: a .sfl file, a run directory, or a log root (its `latest` link, else its newest run). False when
  /// there is no .sfl file there.
  static bool Find(const std::string& path, RunFiles* out, std::string* error);
};

/// Records of one stream in cycle order across the files of a tier, then merged across tiers (a cycle present in
/// both is given once): the whole run at the decimated rate with the full-rate windows filled in. Opens one file
/// at a time.
class StreamCursor {
 public:
  StreamCursor(const RunFiles& run, std::string stream);
  /// The next record (false at the end). `rec` stays valid until the next call; `field` lookups use schema().
  bool Next(const std::uint8_t** rec, std::uint64_t* cycle);
  /// The schema of the file the last record came from (nullptr before the first).
  const StreamSchema* schema() const noexcept { return schema_; }
  const Schema* file_schema() const noexcept { return file_ ? &file_->schema() : nullptr; }
  /// The file the last record came from (kept open while referenced).
  std::shared_ptr<const LogFile> file() const noexcept { return file_; }
  /// Totals over the files read so far.
  std::uint64_t bad_blocks() const noexcept { return bad_; }

 private:
  struct Tier {
    std::vector<std::string> files;
    std::size_t file = 0;
    std::shared_ptr<LogFile> open;
    std::size_t block = 0;
    std::vector<std::uint8_t> buf;
    std::uint32_t index = 0, count = 0, size = 0;
    const StreamSchema* schema = nullptr;
    bool has = false;
    std::uint64_t cycle = 0;
  };
  bool Advance(Tier* t);
  std::string stream_;
  Tier tiers_[2];
  std::vector<std::uint8_t> current_;
  const StreamSchema* schema_ = nullptr;
  std::shared_ptr<const LogFile> file_;
  std::uint64_t bad_ = 0;
  std::uint64_t last_cycle_ = 0;
  bool started_ = false;
};

/// The first header of a run (its schema) and per-file scan reports.
struct RunInfo {
  Schema schema;
  struct File {
    std::string path;
    std::string tier;
    ScanReport report;
    std::map<std::string, std::uint64_t> records;  ///< per stream
    std::map<std::string, std::uint64_t> stored;   ///< bytes of its blocks, per stream
    std::uint64_t first_cycle = 0, last_cycle = 0;
  };
  std::vector<File> files;
};
bool ReadRunInfo(const RunFiles& run, RunInfo* out, std::string* error);

// ---- CSV ----------------------------------------------------------------------------------------------------

/// The columns of the per-tick log.csv of strider-sim before the flight log (the paper's plots, the viewer's
/// CSV path and spreadsheets read them), in order.
const std::vector<std::string>& LegacyLogColumns();
/// The columns of timing.csv: t, cycle, tick_us, wbc_us, planner_us, mpc_solve_ms.
const std::vector<std::string>& LegacyTimingColumns();

struct CsvOptions {
  std::string view = "log";  ///< "log" (log.csv), "timing" (timing.csv), or a stream name (all its fields)
  double from_s = -1e300, to_s = 1e300;  ///< loop-time window [s]
};
/// Writes the CSV of `run` to `out` (a FILE*); returns the rows written, -1 with `error` when the view is unknown
/// or the output cannot be written.
long long WriteCsv(const RunFiles& run, const CsvOptions& opt, std::FILE* out, std::string* error);

/// Copies the records with loop time in [from_s, to_s] of every stream into one new log file `out_path`
/// (the first file's schema, with info cut_from_s / cut_to_s). Returns the records written, -1 with `error`.
long long Cut(const RunFiles& run, double from_s, double to_s, const std::string& out_path, std::string* error);

/// One line per event of the run ("t cycle kind details"), in order; returns the count, -1 with `error`.
long long WriteEvents(const RunFiles& run, std::FILE* out, std::string* error);

}  // namespace strider::firmware::flog
