// Internal to engine/io: the Parquet subset OMF 2 arrays use, read and written, over a small
// Thrift compact-protocol decoder and encoder. Written for Lode from the Apache Parquet format
// specification (parquet.thrift: FileMetaData, SchemaElement, RowGroup, ColumnChunk,
// ColumnMetaData, PageHeader; the RLE / bit-packing hybrid) and the Thrift compact protocol
// specification. Flat schemas only (one level of columns), which is what OMF's arrays are.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

#include "engine/io/io_detail.hpp"
#include "engine/io/omf_detail.hpp"
#include "lode/error.hpp"

namespace lode::io::detail {

namespace {

// ---- Thrift compact protocol: a generic value tree (footers and page headers are small) ----

enum TType : uint8_t {
  kStop = 0, kTrue = 1, kFalse = 2, kByte = 3, kI16 = 4, kI32 = 5, kI64 = 6, kDouble = 7, kBinary = 8,
  kList = 9, kSet = 10, kMap = 11, kStruct = 12
};

struct TValue {
  uint8_t type = kStop;
  int64_t i = 0;  // integers and booleans
  std::string_view s;
  // A struct's fields as two parallel lists: a vector of pairs holding TValue would need TValue
  // complete where it is declared (clang refuses it; a vector of TValue itself is allowed).
  std::vector<int16_t> field_ids;
  std::vector<TValue> fields;  // struct
  std::vector<TValue> items;   // list / set (maps are skipped)

  const TValue* field(int16_t id) const {
    for (std::size_t k = 0; k < field_ids.size(); ++k)
      if (field_ids[k] == id) return &fields[k];
    return nullptr;
  }
  void add_field(int16_t id, TValue v) {
    field_ids.push_back(id);
    fields.push_back(std::move(v));
  }
  int64_t int_or(int16_t id, int64_t fallback) const {
    const TValue* v = field(id);
    return v && v->type != kBinary && v->type != kStruct && v->type != kList ? v->i : fallback;
  }
};

class ThriftReader {
 public:
  ThriftReader(std::string_view bytes, const std::string& name, std::size_t base)
      : b_(bytes), name_(name), base_(base) {}

  TValue read_struct(int depth = 0) {
    if (depth > 24) fail("Thrift structures nested too deeply");
    TValue v;
    v.type = kStruct;
    int16_t last = 0;
    for (;;) {
      const uint8_t h = byte();
      if (h == kStop) return v;
      const uint8_t type = h & 0x0f;
      const int delta = h >> 4;
      int16_t id = 0;
      if (delta != 0) id = static_cast<int16_t>(last + delta);
      else id = static_cast<int16_t>(zigzag(varint()));
      last = id;
      if (type == kTrue || type == kFalse) {
        TValue f;
        f.type = kTrue;
        f.i = type == kTrue ? 1 : 0;
        v.add_field(id, std::move(f));
      } else {
        v.add_field(id, value(type, depth + 1));
      }
      if (v.fields.size() > 4096) fail("a Thrift structure with too many fields");
    }
  }

  [[nodiscard]] std::size_t pos() const noexcept { return p_; }

 private:
  [[noreturn]] void fail(const std::string& what) const { fail_byte(name_, base_ + p_, what); }

  uint8_t byte() {
    if (p_ >= b_.size()) fail("truncated Thrift metadata");
    return static_cast<uint8_t>(b_[p_++]);
  }
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const uint8_t c = byte();
      v |= uint64_t{c & 0x7fu} << shift;
      if (!(c & 0x80)) return v;
    }
    fail("bad Thrift varint");
  }
  static int64_t zigzag(uint64_t v) { return static_cast<int64_t>(v >> 1) ^ -static_cast<int64_t>(v & 1); }

  TValue value(uint8_t type, int depth) {
    if (depth > 24) fail("Thrift structures nested too deeply");
    TValue v;
    v.type = type;
    switch (type) {
      case kTrue:
      case kFalse: v.i = byte() == kTrue ? 1 : 0; v.type = kTrue; break;  // inside a list: one byte
      case kByte: v.i = static_cast<int8_t>(byte()); break;
      case kI16:
      case kI32:
      case kI64: v.i = zigzag(varint()); break;
      case kDouble:
        if (b_.size() - p_ < 8) fail("truncated Thrift double");
        p_ += 8;
        break;
      case kBinary: {
        const uint64_t n = varint();
        if (n > b_.size() - p_) fail("a Thrift string runs past the end");
        v.s = b_.substr(p_, static_cast<std::size_t>(n));
        p_ += static_cast<std::size_t>(n);
        break;
      }
      case kList:
      case kSet: {
        const uint8_t h = byte();
        uint64_t n = h >> 4;
        if (n == 15) n = varint();
        const uint8_t et = h & 0x0f;
        if (n > b_.size() - p_) fail("a Thrift list longer than its bytes");
        v.items.reserve(static_cast<std::size_t>(n));
        for (uint64_t k = 0; k < n; ++k) v.items.push_back(value(et, depth + 1));
        break;
      }
      case kMap: {
        const uint64_t n = varint();
        if (n > b_.size() - p_) fail("a Thrift map longer than its bytes");
        if (n == 0) break;
        const uint8_t kv = byte();
        for (uint64_t k = 0; k < n; ++k) {
          value(kv >> 4, depth + 1);
          value(kv & 0x0f, depth + 1);
        }
        break;
      }
      case kStruct: return read_struct(depth);
      default: fail("unknown Thrift type " + std::to_string(type));
    }
    return v;
  }

  std::string_view b_;
  const std::string& name_;
  std::size_t base_;
  std::size_t p_ = 0;
};

// ---- Parquet enums (parquet.thrift) ----

enum PhysicalType { kBoolean = 0, kInt32 = 1, kInt64 = 2, kInt96 = 3, kFloat = 4, kDoubleT = 5, kByteArray = 6, kFixed = 7 };
enum Encoding { kPlain = 0, kPlainDictionary = 2, kRle = 3, kBitPacked = 4, kRleDictionary = 8 };
enum Codec { kUncompressed = 0, kGzip = 2 };
enum PageType { kDataPage = 0, kIndexPage = 1, kDictionaryPage = 2, kDataPageV2 = 3 };

const char* encoding_name(int64_t e) {
  switch (e) {
    case 0: return "PLAIN";
    case 2: return "PLAIN_DICTIONARY";
    case 3: return "RLE";
    case 4: return "BIT_PACKED";
    case 5: return "DELTA_BINARY_PACKED";
    case 6: return "DELTA_LENGTH_BYTE_ARRAY";
    case 7: return "DELTA_BYTE_ARRAY";
    case 8: return "RLE_DICTIONARY";
    case 9: return "BYTE_STREAM_SPLIT";
  }
  return "unknown";
}
const char* codec_name(int64_t c) {
  switch (c) {
    case 0: return "UNCOMPRESSED";
    case 1: return "SNAPPY";
    case 2: return "GZIP";
    case 3: return "LZO";
    case 4: return "BROTLI";
    case 5: return "LZ4";
    case 6: return "ZSTD";
    case 7: return "LZ4_RAW";
  }
  return "unknown";
}
const char* type_name(int64_t t) {
  switch (t) {
    case 0: return "BOOLEAN";
    case 1: return "INT32";
    case 2: return "INT64";
    case 3: return "INT96";
    case 4: return "FLOAT";
    case 5: return "DOUBLE";
    case 6: return "BYTE_ARRAY";
    case 7: return "FIXED_LEN_BYTE_ARRAY";
  }
  return "unknown";
}

struct Leaf {
  std::string name;
  int64_t type = 0;
  bool optional = false, is_unsigned = false;
};

}  // namespace

// The RLE / bit-packing hybrid (without a length prefix) of `count` values of `width` bits.
void decode_rle_hybrid(std::string_view b, int width, std::size_t count, std::vector<uint32_t>& out, const std::string& where) {
  if (width < 0 || width > 32) fail_file(where, "bad RLE bit width " + std::to_string(width));
  out.clear();
  std::size_t p = 0;
  const std::size_t value_bytes = (static_cast<std::size_t>(width) + 7) / 8;
  while (out.size() < count) {
    uint64_t header = 0;
    for (int shift = 0;; shift += 7) {
      if (p >= b.size() || shift > 35) fail_file(where, "truncated RLE run header");
      const auto c = static_cast<uint8_t>(b[p++]);
      header |= uint64_t{c & 0x7fu} << shift;
      if (!(c & 0x80)) break;
    }
    if (header & 1) {  // bit-packed: (header >> 1) groups of 8 values
      const uint64_t groups = header >> 1;
      if (groups > (b.size() - p) + 1) fail_file(where, "a bit-packed run longer than its page");
      const std::size_t bytes = static_cast<std::size_t>(groups) * static_cast<std::size_t>(width);
      if (bytes > b.size() - p) fail_file(where, "a bit-packed run longer than its page");
      const std::size_t n = static_cast<std::size_t>(groups) * 8;
      for (std::size_t k = 0; k < n && out.size() < count; ++k) {
        uint64_t v = 0;
        const std::size_t bit = k * static_cast<std::size_t>(width);
        for (int w = 0; w < width; ++w) {
          const std::size_t at = bit + static_cast<std::size_t>(w);
          if ((static_cast<uint8_t>(b[p + at / 8]) >> (at % 8)) & 1) v |= uint64_t{1} << w;
        }
        out.push_back(static_cast<uint32_t>(v));
      }
      p += bytes;
    } else {
      const uint64_t run = header >> 1;
      if (value_bytes > b.size() - p) fail_file(where, "truncated RLE run");
      uint32_t v = 0;
      for (std::size_t k = 0; k < value_bytes; ++k) v |= uint32_t{static_cast<uint8_t>(b[p + k])} << (8 * k);
      p += value_bytes;
      if (run == 0) fail_file(where, "an empty RLE run");
      const std::size_t take = static_cast<std::size_t>(std::min<uint64_t>(run, count - out.size()));
      out.insert(out.end(), take, v);
    }
  }
}

namespace {

void decode_hybrid(std::string_view b, int width, std::size_t count, std::vector<uint32_t>& out, const std::string& where) {
  decode_rle_hybrid(b, width, count, out, where);
}

// Appends `n` PLAIN values of a leaf's type from `b` to the column.
void append_plain(std::string_view b, std::size_t n, const Leaf& leaf, ParquetColumn& col, const std::string& where) {
  const std::size_t width = leaf.type == kInt64 || leaf.type == kDoubleT ? 8 : 4;
  if (n > b.size() / width) fail_file(where, "PLAIN values run past the end of their page");
  const char* p = b.data();
  for (std::size_t k = 0; k < n; ++k, p += width) {
    switch (leaf.type) {
      case kInt32: {
        const auto v = load_le<int32_t>(p);
        col.integer.push_back(leaf.is_unsigned ? int64_t{static_cast<uint32_t>(v)} : int64_t{v});
        break;
      }
      case kInt64: col.integer.push_back(load_le<int64_t>(p)); break;
      case kFloat: col.real.push_back(static_cast<double>(load_le<float>(p))); break;
      default: col.real.push_back(load_le<double>(p)); break;
    }
  }
}

std::size_t column_size(const ParquetColumn& c) { return c.floating ? c.real.size() : c.integer.size(); }

void read_chunk(std::string_view file, const TValue& meta, const Leaf& leaf, std::size_t max_values,
                ParquetColumn& col, const std::string& name) {
  const std::string where = name + ": column " + quote(leaf.name);
  const int64_t codec = meta.int_or(4, 0);
  if (codec != kUncompressed && codec != kGzip)
    fail_file(where, std::string("unsupported Parquet compression codec ") + codec_name(codec) + " (" +
                         std::to_string(codec) + "; Lode reads UNCOMPRESSED and GZIP)");
  const int64_t num_values = meta.int_or(5, -1);
  const int64_t data_offset = meta.int_or(9, -1);
  const int64_t dict_offset = meta.int_or(11, -1);
  const int64_t total = meta.int_or(7, -1);
  if (num_values < 0 || data_offset < 0 || total < 0) fail_file(where, "column metadata without its sizes");
  if (static_cast<uint64_t>(num_values) > max_values)
    fail_file(where, std::to_string(num_values) + " values, more than the " + std::to_string(max_values) + " expected");
  int64_t start = data_offset;
  if (dict_offset > 0 && dict_offset < start) start = dict_offset;
  if (static_cast<uint64_t>(start) > file.size() || static_cast<uint64_t>(total) > file.size() - static_cast<uint64_t>(start))
    fail_file(where, "the column chunk lies outside the file");
  const std::string_view chunk = file.substr(static_cast<std::size_t>(start), static_cast<std::size_t>(total));
  const std::size_t before = column_size(col);
  const auto wanted = static_cast<std::size_t>(num_values);
  ParquetColumn dict;
  dict.floating = col.floating;
  bool have_dict = false;
  std::vector<uint32_t> levels, indices;
  std::size_t p = 0;
  while (column_size(col) - before < wanted) {
    if (p >= chunk.size()) fail_file(where, "the column chunk ends before its " + std::to_string(wanted) + " values");
    ThriftReader tr(chunk.substr(p), where, static_cast<std::size_t>(start) + p);
    const TValue header = tr.read_struct();
    p += tr.pos();
    const int64_t type = header.int_or(1, -1);
    const int64_t usize = header.int_or(2, -1), csize = header.int_or(3, -1);
    if (usize < 0 || csize < 0 || static_cast<uint64_t>(csize) > chunk.size() - p)
      fail_file(where, "a page runs past the end of its column chunk");
    std::string_view page = chunk.substr(p, static_cast<std::size_t>(csize));
    p += static_cast<std::size_t>(csize);
    if (type == kIndexPage) continue;
    if (type != kDataPage && type != kDictionaryPage && type != kDataPageV2)
      fail_file(where, "unknown Parquet page type " + std::to_string(type));
    // Data page v2: levels come uncompressed before the (maybe compressed) values.
    std::string_view level_bytes;
    bool compressed = codec == kGzip;
    const TValue* h = nullptr;
    if (type == kDataPageV2) {
      h = header.field(8);
      if (!h || h->type != kStruct) fail_file(where, "a v2 data page without its header");
      const int64_t dl = h->int_or(5, 0), rl = h->int_or(6, 0);
      if (dl < 0 || rl < 0 || static_cast<uint64_t>(dl) + static_cast<uint64_t>(rl) > page.size())
        fail_file(where, "v2 page levels longer than the page");
      if (rl != 0) fail_file(where, "repeated (nested) columns are not supported");
      level_bytes = page.substr(0, static_cast<std::size_t>(dl));
      page = page.substr(static_cast<std::size_t>(dl));
      if (h->int_or(7, 1) == 0) compressed = false;
    }
    std::string inflated;
    if (compressed) {
      const auto limit = std::min<std::size_t>(static_cast<std::size_t>(usize), 16 * max_values + 4096);
      inflated = inflate_stream(page, true, limit, where);
      page = inflated;
    }
    if (type == kDictionaryPage) {
      const TValue* dh = header.field(7);
      if (!dh || dh->type != kStruct) fail_file(where, "a dictionary page without its header");
      const int64_t n = dh->int_or(1, -1), enc = dh->int_or(2, kPlain);
      if (enc != kPlain && enc != kPlainDictionary)
        fail_file(where, std::string("unsupported dictionary encoding ") + encoding_name(enc));
      if (n < 0) fail_file(where, "a dictionary page without its count");
      dict.real.clear();
      dict.integer.clear();
      append_plain(page, static_cast<std::size_t>(n), leaf, dict, where);
      have_dict = true;
      continue;
    }
    int64_t n = 0, enc = 0;
    if (type == kDataPage) {
      h = header.field(5);
      if (!h || h->type != kStruct) fail_file(where, "a data page without its header");
      n = h->int_or(1, -1);
      enc = h->int_or(2, -1);
    } else {
      n = h->int_or(1, -1);
      enc = h->int_or(4, -1);
      if (h->int_or(2, 0) != 0) fail_file(where, "null values are not supported in OMF arrays");
    }
    if (n < 0 || static_cast<uint64_t>(n) > wanted - (column_size(col) - before))
      fail_file(where, "a data page with more values than its column");
    const auto count = static_cast<std::size_t>(n);
    if (leaf.optional) {
      // Definition levels of width 1; every value must be present.
      if (type == kDataPage) {
        const int64_t level_enc = h->int_or(3, kRle);
        if (level_enc != kRle) fail_file(where, std::string("unsupported definition-level encoding ") + encoding_name(level_enc));
        if (page.size() < 4) fail_file(where, "truncated definition levels");
        const uint32_t len = load_le<uint32_t>(page.data());
        if (len > page.size() - 4) fail_file(where, "definition levels longer than the page");
        level_bytes = page.substr(4, len);
        page = page.substr(4 + std::size_t{len});
      }
      decode_hybrid(level_bytes, 1, count, levels, where);
      for (uint32_t l : levels)
        if (l != 1) fail_file(where, "null values are not supported in OMF arrays");
    }
    if (enc == kPlain) {
      append_plain(page, count, leaf, col, where);
    } else if (enc == kPlainDictionary || enc == kRleDictionary) {
      if (!have_dict) fail_file(where, "dictionary-encoded values without a dictionary page");
      if (page.empty()) fail_file(where, "truncated dictionary indices");
      decode_hybrid(page.substr(1), static_cast<uint8_t>(page[0]), count, indices, where);
      const std::size_t dn = column_size(dict);
      for (uint32_t k : indices) {
        if (k >= dn) fail_file(where, "a dictionary index out of range");
        if (col.floating) col.real.push_back(dict.real[k]);
        else col.integer.push_back(dict.integer[k]);
      }
    } else {
      fail_file(where, std::string("unsupported Parquet encoding ") + encoding_name(enc) + " (" + std::to_string(enc) +
                           "; Lode reads PLAIN and dictionary encodings)");
    }
  }
}

// ---- writing ----

class ThriftWriter {
 public:
  std::string out;
  void field(int16_t id, uint8_t type) {
    const int delta = id - last_.back();
    if (delta > 0 && delta <= 15) {
      out += static_cast<char>((delta << 4) | type);
    } else {
      out += static_cast<char>(type);
      varint(zig(id));
    }
    last_.back() = id;
  }
  void i32(int16_t id, int64_t v) { field(id, kI32), varint(zig(v)); }
  void i64(int16_t id, int64_t v) { field(id, kI64), varint(zig(v)); }
  void boolean(int16_t id, bool v) { field(id, v ? kTrue : kFalse); }
  void str(int16_t id, std::string_view s) {
    field(id, kBinary);
    varint(s.size());
    out += s;
  }
  void begin_struct(int16_t id) {
    field(id, kStruct);
    last_.push_back(0);
  }
  void begin_list_item() { last_.push_back(0); }
  void end_struct() {
    out += static_cast<char>(kStop);
    last_.pop_back();
  }
  void list(int16_t id, uint8_t elem, std::size_t n) {
    field(id, kList);
    list_header(elem, n);
  }
  void list_header(uint8_t elem, std::size_t n) {
    if (n < 15) {
      out += static_cast<char>((n << 4) | elem);
    } else {
      out += static_cast<char>(0xf0 | elem);
      varint(n);
    }
  }
  void varint(uint64_t v) {
    while (v >= 0x80) {
      out += static_cast<char>((v & 0x7f) | 0x80);
      v >>= 7;
    }
    out += static_cast<char>(v);
  }
  static uint64_t zig(int64_t v) { return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63); }

 private:
  std::vector<int16_t> last_{0};
};

// One column's pages: a PLAIN data page, or a PLAIN dictionary page of the distinct values (in
// order of first appearance) and an RLE_DICTIONARY data page of bit-packed indices; GZIP'd or not.
struct ColumnPages {
  std::string bytes;
  std::size_t uncompressed = 0;
  std::size_t data_offset = 0, dict_offset = 0;  // relative to the chunk start
  bool has_dict = false;
};

std::string page_header(int64_t type, std::size_t usize, std::size_t csize, std::size_t n, int64_t encoding) {
  ThriftWriter h;
  h.i32(1, type);
  h.i32(2, static_cast<int64_t>(usize));
  h.i32(3, static_cast<int64_t>(csize));
  if (type == kDictionaryPage) {
    h.begin_struct(7);
    h.i32(1, static_cast<int64_t>(n));
    h.i32(2, kPlain);
    h.end_struct();
  } else {
    h.begin_struct(5);
    h.i32(1, static_cast<int64_t>(n));
    h.i32(2, encoding);
    h.i32(3, kRle);
    h.i32(4, kRle);
    h.end_struct();
  }
  h.end_struct();
  return h.out;
}

ColumnPages column_pages(const std::string& plain, std::size_t width, std::size_t rows, const ParquetWriteOptions& o) {
  ColumnPages c;
  auto add_page = [&](int64_t type, const std::string& body, std::size_t n, int64_t encoding) {
    const std::string stored = o.gzip ? gzip_stream(body) : body;
    const std::string h = page_header(type, body.size(), stored.size(), n, encoding);
    c.bytes += h;
    c.bytes += stored;
    c.uncompressed += h.size() + body.size();
  };
  if (!o.dictionary) {
    add_page(kDataPage, plain, rows, kPlain);
    return c;
  }
  std::vector<std::string_view> dict;
  std::vector<uint32_t> index(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    const std::string_view v(plain.data() + r * width, width);
    const auto it = std::find(dict.begin(), dict.end(), v);
    index[r] = static_cast<uint32_t>(it - dict.begin());
    if (it == dict.end()) dict.push_back(v);
  }
  std::string dict_bytes;
  for (std::string_view v : dict) dict_bytes += v;
  int bits = 0;
  while ((std::size_t{1} << bits) < dict.size()) ++bits;
  std::string data(1, static_cast<char>(bits));
  const std::size_t groups = (rows + 7) / 8;
  if (groups > 0) {
    ThriftWriter v;
    v.varint((groups << 1) | 1);
    data += v.out;
    std::string packed(groups * static_cast<std::size_t>(bits), '\0');
    for (std::size_t r = 0; r < rows; ++r)
      for (int k = 0; k < bits; ++k)
        if ((index[r] >> k) & 1) {
          const std::size_t bit = r * static_cast<std::size_t>(bits) + static_cast<std::size_t>(k);
          packed[bit / 8] = static_cast<char>(packed[bit / 8] | (1 << (bit % 8)));
        }
    data += packed;
  }
  c.has_dict = true;
  c.dict_offset = 0;
  add_page(kDictionaryPage, dict_bytes, dict.size(), kPlain);
  c.data_offset = c.bytes.size();
  add_page(kDataPage, data, rows, kRleDictionary);
  return c;
}

std::string write_parquet(const std::vector<std::string>& names, const std::vector<std::string>& values,
                          std::size_t rows, bool doubles, const ParquetWriteOptions& options) {
  std::string file = "PAR1";
  std::vector<ColumnPages> pages;
  std::vector<std::size_t> offsets;
  for (const std::string& v : values) {
    pages.push_back(column_pages(v, doubles ? 8 : 4, rows, options));
    offsets.push_back(file.size());
    file += pages.back().bytes;
  }
  ThriftWriter m;
  m.i32(1, 1);  // version
  m.list(2, kStruct, names.size() + 1);
  m.begin_list_item();
  m.str(4, "schema");
  m.i32(5, static_cast<int64_t>(names.size()));
  m.end_struct();
  for (const std::string& n : names) {
    m.begin_list_item();
    m.i32(1, doubles ? kDoubleT : kInt32);
    m.i32(3, 0);  // REQUIRED
    m.str(4, n);
    if (!doubles) {
      m.i32(6, 13);  // converted type UINT_32
      m.begin_struct(10);  // logical type: INTEGER(bitWidth 32, unsigned)
      m.begin_struct(10);
      m.field(1, kByte);
      m.out += static_cast<char>(32);
      m.boolean(2, false);
      m.end_struct();
      m.end_struct();
    }
    m.end_struct();
  }
  m.i64(3, static_cast<int64_t>(rows));
  m.list(4, kStruct, 1);
  m.begin_list_item();
  m.list(1, kStruct, names.size());
  std::size_t total = 0;
  for (std::size_t c = 0; c < names.size(); ++c) {
    m.begin_list_item();
    m.i64(2, static_cast<int64_t>(offsets[c]));
    m.begin_struct(3);
    const ColumnPages& pc = pages[c];
    m.i32(1, doubles ? kDoubleT : kInt32);
    m.list(2, kI32, pc.has_dict ? 3 : 2);
    m.varint(ThriftWriter::zig(kPlain));
    m.varint(ThriftWriter::zig(kRle));
    if (pc.has_dict) m.varint(ThriftWriter::zig(kRleDictionary));
    m.list(3, kBinary, 1);
    m.varint(names[c].size());
    m.out += names[c];
    m.i32(4, options.gzip ? kGzip : kUncompressed);
    m.i64(5, static_cast<int64_t>(rows));
    m.i64(6, static_cast<int64_t>(pc.uncompressed));
    m.i64(7, static_cast<int64_t>(pc.bytes.size()));
    m.i64(9, static_cast<int64_t>(offsets[c] + pc.data_offset));
    if (pc.has_dict) m.i64(11, static_cast<int64_t>(offsets[c] + pc.dict_offset));
    m.end_struct();
    m.end_struct();
    total += pc.uncompressed;
  }
  m.i64(2, static_cast<int64_t>(total));
  m.i64(3, static_cast<int64_t>(rows));
  m.end_struct();
  m.str(6, "Lode");
  m.end_struct();
  file += m.out;
  char len[4];
  store_le(len, static_cast<uint32_t>(m.out.size()));
  file.append(len, 4);
  file += "PAR1";
  return file;
}

}  // namespace

std::vector<ParquetColumn> read_parquet(std::string_view b, std::size_t max_values, const std::string& name) {
  if (b.size() < 12 || b.substr(0, 4) != "PAR1" || b.substr(b.size() - 4) != "PAR1")
    fail_file(name, "not a Parquet file (no PAR1 magic at both ends)");
  const uint32_t footer = load_le<uint32_t>(b.data() + b.size() - 8);
  if (footer > b.size() - 12) fail_file(name, "the Parquet footer length runs past the start of the file");
  const std::size_t footer_at = b.size() - 8 - footer;
  ThriftReader tr(b.substr(footer_at, footer), name, footer_at);
  const TValue meta = tr.read_struct();
  const TValue* schema = meta.field(2);
  if (!schema || schema->type != kList || schema->items.empty()) fail_file(name, "Parquet footer without a schema");
  const TValue& root = schema->items[0];
  const int64_t children = root.int_or(5, 0);
  if (children < 0 || static_cast<std::size_t>(children) != schema->items.size() - 1)
    fail_file(name, "nested Parquet schemas are not supported (OMF arrays are flat)");
  std::vector<Leaf> leaves;
  std::vector<ParquetColumn> cols;
  for (std::size_t k = 1; k < schema->items.size(); ++k) {
    const TValue& e = schema->items[k];
    Leaf leaf;
    const TValue* n = e.field(4);
    leaf.name = n && n->type == kBinary ? std::string(n->s) : std::string();
    if (e.int_or(5, 0) != 0) fail_file(name + ": column " + quote(leaf.name), "nested Parquet columns are not supported");
    leaf.type = e.int_or(1, -1);
    const int64_t rep = e.int_or(3, 0);
    if (rep == 2) fail_file(name + ": column " + quote(leaf.name), "repeated Parquet columns are not supported");
    leaf.optional = rep == 1;
    if (e.int_or(6, -1) == 13 || e.int_or(6, -1) == 14) leaf.is_unsigned = true;
    if (const TValue* logical = e.field(10); logical && logical->type == kStruct) {
      if (const TValue* integer = logical->field(10); integer && integer->type == kStruct) {
        if (const TValue* sign = integer->field(2); sign && sign->i == 0) leaf.is_unsigned = true;
      }
    }
    if (leaf.type != kInt32 && leaf.type != kInt64 && leaf.type != kFloat && leaf.type != kDoubleT)
      fail_file(name + ": column " + quote(leaf.name),
                std::string("unsupported Parquet type ") + type_name(leaf.type) + " (Lode reads INT32 INT64 FLOAT DOUBLE)");
    ParquetColumn c;
    c.name = leaf.name;
    c.floating = leaf.type == kFloat || leaf.type == kDoubleT;
    c.is_float32 = leaf.type == kFloat;
    cols.push_back(std::move(c));
    leaves.push_back(std::move(leaf));
  }
  const int64_t rows = meta.int_or(3, -1);
  if (rows < 0 || static_cast<uint64_t>(rows) > max_values)
    fail_file(name, "Parquet row count " + std::to_string(rows) + " beyond the " + std::to_string(max_values) + " expected");
  const TValue* groups = meta.field(4);
  if (rows > 0 && (!groups || groups->type != kList)) fail_file(name, "Parquet footer without row groups");
  if (groups && groups->type == kList) {
    for (const TValue& g : groups->items) {
      const TValue* chunks = g.field(1);
      if (!chunks || chunks->type != kList || chunks->items.size() != leaves.size())
        fail_file(name, "a Parquet row group whose columns do not match the schema");
      for (std::size_t c = 0; c < leaves.size(); ++c) {
        const TValue* cm = chunks->items[c].field(3);
        if (!cm || cm->type != kStruct) fail_file(name + ": column " + quote(leaves[c].name), "a column chunk without metadata (external files are not supported)");
        if (cm->int_or(1, -1) != leaves[c].type) fail_file(name + ": column " + quote(leaves[c].name), "column chunk type differs from the schema");
        read_chunk(b, *cm, leaves[c], static_cast<std::size_t>(rows) - column_size(cols[c]), cols[c], name);
      }
    }
  }
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (column_size(cols[c]) != static_cast<std::size_t>(rows))
      fail_file(name + ": column " + quote(cols[c].name), std::to_string(column_size(cols[c])) + " values for " +
                                                              std::to_string(rows) + " rows");
  return cols;
}

std::string write_parquet_doubles(const std::vector<std::string>& names,
                                  const std::vector<const std::vector<double>*>& columns,
                                  const ParquetWriteOptions& options) {
  std::vector<std::string> values;
  const std::size_t rows = columns.empty() ? 0 : columns[0]->size();
  for (const auto* c : columns) {
    std::string v(c->size() * 8, '\0');
    for (std::size_t i = 0; i < c->size(); ++i) store_le(v.data() + 8 * i, (*c)[i]);
    values.push_back(std::move(v));
  }
  return write_parquet(names, values, rows, true, options);
}

std::string write_parquet_uint32(const std::vector<std::string>& names, const std::vector<std::vector<uint32_t>>& columns,
                                 const ParquetWriteOptions& options) {
  std::vector<std::string> values;
  const std::size_t rows = columns.empty() ? 0 : columns[0].size();
  for (const auto& c : columns) {
    std::string v(c.size() * 4, '\0');
    for (std::size_t i = 0; i < c.size(); ++i) store_le(v.data() + 4 * i, c[i]);
    values.push_back(std::move(v));
  }
  return write_parquet(names, values, rows, false, options);
}

}  // namespace lode::io::detail
