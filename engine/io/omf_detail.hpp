// Internal to engine/io: the container formats under OMF, written for Lode (no code from other
// projects): ZIP archives with stored members (zip.cpp), zlib / gzip streams (zip.cpp), the
// Thrift compact protocol and the Parquet subset OMF 2 arrays use (parquet.cpp).
// Every reader works on bytes in memory, checks every offset and size against them, and throws
// InvalidInput naming `name` (the file, plus the member or element inside it) on anything it
// cannot read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lode::io::detail {

// ---- ZIP (PKWARE APPNOTE 6.3): stored members only, ZIP64 read ----

struct ZipMember {
  std::string name;
  std::string_view data;  ///< a view into the archive's bytes
};

/// The members of a ZIP archive, in central-directory order, each checked against its CRC-32.
/// Compressed members, encrypted members and multi-disk archives give InvalidInput naming the
/// member and the method.
/// `check_crc` false skips the CRC check (the fuzz harness re-zips mutated members with it).
std::vector<ZipMember> read_zip(std::string_view bytes, const std::string& name, bool check_crc = true);
/// The archive comment ("" when none).
std::string zip_comment(std::string_view bytes, const std::string& name);

struct ZipInput {
  std::string name;
  std::string data;
};
/// A ZIP archive of stored members (fixed time stamp 1980-01-01 00:00, so the bytes depend only
/// on the inputs) with `comment` as the archive comment. Throws InvalidInput beyond 4 GiB.
std::string write_zip(const std::vector<ZipInput>& members, std::string_view comment);

uint32_t crc32_of(std::string_view bytes) noexcept;

// ---- zlib ----

/// Inflates a zlib (`gzip` false) or gzip (`gzip` true) stream; InvalidInput naming `name` when it
/// is corrupt, truncated, or would inflate to more than `max_out` bytes.
std::string inflate_stream(std::string_view in, bool gzip, std::size_t max_out, const std::string& name);
/// Deflates into a gzip stream with a fixed header (no time stamp, no name): deterministic bytes.
std::string gzip_stream(std::string_view in);

// ---- Parquet ----

/// One column of a flat Parquet file, decoded. Floating columns (FLOAT, DOUBLE) fill `real`,
/// integer columns (INT32, INT64; INT32 with the unsigned logical or converted type read as
/// uint32) fill `integer`.
struct ParquetColumn {
  std::string name;
  bool floating = false;
  bool is_float32 = false;  ///< FLOAT (32-bit) when floating
  std::vector<double> real;
  std::vector<int64_t> integer;
};

/// Reads every column of a flat Parquet file (one level of required or optional-without-nulls
/// columns; any number of row groups and pages). Supported: PLAIN, PLAIN_DICTIONARY and
/// RLE_DICTIONARY values, RLE definition levels, data pages v1 and v2, UNCOMPRESSED and GZIP
/// pages. Anything else gives InvalidInput naming the column and the encoding or codec.
/// `max_values` bounds the values of one column (decompression bombs).
std::vector<ParquetColumn> read_parquet(std::string_view bytes, std::size_t max_values, const std::string& name);

/// The RLE / bit-packing hybrid of Parquet (no length prefix): `count` values of `width` bits.
void decode_rle_hybrid(std::string_view bytes, int width, std::size_t count, std::vector<uint32_t>& out,
                       const std::string& where);

/// How write_parquet_* encode pages. OMF files Lode writes use the defaults; the others exist so
/// that the tests exercise the reader's dictionary and GZIP paths on files of known content.
struct ParquetWriteOptions {
  bool gzip = false;        ///< GZIP pages (default UNCOMPRESSED)
  bool dictionary = false;  ///< a PLAIN dictionary page + RLE_DICTIONARY indices (bit-packed runs)
};

/// A Parquet file of one row group, required columns, one data page each (PLAIN by default):
/// DOUBLE columns, or INT32 columns with the unsigned 32-bit logical type.
std::string write_parquet_doubles(const std::vector<std::string>& names,
                                  const std::vector<const std::vector<double>*>& columns,
                                  const ParquetWriteOptions& options = {});
std::string write_parquet_uint32(const std::vector<std::string>& names, const std::vector<std::vector<uint32_t>>& columns,
                                 const ParquetWriteOptions& options = {});

}  // namespace lode::io::detail
