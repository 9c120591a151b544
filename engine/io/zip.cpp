// Internal to engine/io: ZIP archives of stored members (read, with ZIP64; write) and zlib / gzip
// streams, for OMF. Written from PKWARE's APPNOTE (local headers, central directory, end of
// central directory and its ZIP64 record) and RFC 1950-1952 through zlib.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include "engine/io/io_detail.hpp"
#include "engine/io/omf_detail.hpp"
#include "lode/error.hpp"

namespace lode::io::detail {

namespace {

constexpr uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr uint32_t kEnd64Sig = 0x06064b50, kEnd64LocatorSig = 0x07064b50;

uint16_t u16(std::string_view b, std::size_t at) { return load_le<uint16_t>(b.data() + at); }
uint32_t u32(std::string_view b, std::size_t at) { return load_le<uint32_t>(b.data() + at); }
uint64_t u64(std::string_view b, std::size_t at) { return load_le<uint64_t>(b.data() + at); }

struct EndRecord {
  std::size_t at = 0;  // offset of the end-of-central-directory record
  uint64_t entries = 0, cd_size = 0, cd_offset = 0;
  std::string_view comment;
};

EndRecord find_end(std::string_view b, const std::string& name) {
  if (b.size() < 22) fail_file(name, "not a ZIP archive (too short for an end-of-central-directory record)");
  // The record is 22 bytes plus a comment of at most 65535: search backwards for its signature
  // with a comment length that reaches exactly the end of the file.
  const std::size_t lowest = b.size() >= 22 + 65535 ? b.size() - 22 - 65535 : 0;
  for (std::size_t at = b.size() - 22 + 1; at-- > lowest;) {
    if (u32(b, at) != kEndSig) continue;
    const uint16_t comment = u16(b, at + 20);
    if (at + 22 + comment != b.size()) continue;
    EndRecord e;
    e.at = at;
    if (u16(b, at + 4) != 0 || u16(b, at + 6) != 0) fail_byte(name, at, "multi-disk ZIP archives are not supported");
    e.entries = u16(b, at + 10);
    e.cd_size = u32(b, at + 12);
    e.cd_offset = u32(b, at + 16);
    e.comment = b.substr(at + 22, comment);
    if ((e.entries == 0xffff || e.cd_size == 0xffffffffu || e.cd_offset == 0xffffffffu) && at >= 20 &&
        u32(b, at - 20) == kEnd64LocatorSig) {
      const uint64_t rec = u64(b, at - 20 + 8);
      if (rec > b.size() || b.size() - rec < 56 || u32(b, static_cast<std::size_t>(rec)) != kEnd64Sig)
        fail_byte(name, at - 20, "ZIP64 locator points outside the file");
      const auto r = static_cast<std::size_t>(rec);
      e.entries = u64(b, r + 32);
      e.cd_size = u64(b, r + 40);
      e.cd_offset = u64(b, r + 48);
    }
    if (e.cd_offset > b.size() || e.cd_size > b.size() - e.cd_offset)
      fail_byte(name, at, "the central directory lies outside the file");
    return e;
  }
  fail_file(name, "not a ZIP archive (no end-of-central-directory record)");
}

// ZIP64 extended information (extra field 0x0001): the 64-bit values of the fields set to all ones.
void read_zip64_extra(std::string_view extra, uint64_t& usize, uint64_t& csize, uint64_t& offset, std::size_t at,
                      const std::string& name) {
  std::size_t p = 0;
  while (p + 4 <= extra.size()) {
    const uint16_t id = u16(extra, p), len = u16(extra, p + 2);
    if (p + 4 + len > extra.size()) fail_byte(name, at, "truncated ZIP extra field");
    if (id == 1) {
      std::size_t q = p + 4;
      auto take = [&](uint64_t& v) {
        if (v != 0xffffffffu) return;
        if (q + 8 > p + 4 + len) fail_byte(name, at, "truncated ZIP64 extra field");
        v = u64(extra, q);
        q += 8;
      };
      take(usize);
      take(csize);
      take(offset);
    }
    p += 4 + std::size_t{len};
  }
}

void put16(std::string& s, uint16_t v) {
  char b[2];
  store_le(b, v);
  s.append(b, 2);
}
void put32(std::string& s, uint32_t v) {
  char b[4];
  store_le(b, v);
  s.append(b, 4);
}

}  // namespace

uint32_t crc32_of(std::string_view bytes) noexcept {
  uLong crc = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const std::size_t n = std::min<std::size_t>(bytes.size() - done, 1u << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + done), static_cast<uInt>(n));
    done += n;
  }
  return static_cast<uint32_t>(crc);
}

std::string zip_comment(std::string_view bytes, const std::string& name) {
  return std::string(find_end(bytes, name).comment);
}

std::vector<ZipMember> read_zip(std::string_view b, const std::string& name, bool check_crc) {
  const EndRecord end = find_end(b, name);
  std::vector<ZipMember> members;
  std::size_t p = static_cast<std::size_t>(end.cd_offset);
  const std::size_t cd_end = p + static_cast<std::size_t>(end.cd_size);
  // Every central entry takes at least 46 bytes: a count beyond that is a lie.
  if (end.entries > end.cd_size / 46) fail_byte(name, end.at, "the ZIP entry count exceeds its central directory");
  members.reserve(static_cast<std::size_t>(end.entries));
  for (uint64_t i = 0; i < end.entries; ++i) {
    if (p + 46 > cd_end || u32(b, p) != kCentralSig) fail_byte(name, p, "bad ZIP central directory entry");
    const uint16_t flags = u16(b, p + 8), method = u16(b, p + 10);
    const uint32_t crc = u32(b, p + 16);
    uint64_t csize = u32(b, p + 20), usize = u32(b, p + 24);
    const uint16_t name_len = u16(b, p + 28), extra_len = u16(b, p + 30), comment_len = u16(b, p + 32);
    uint64_t offset = u32(b, p + 42);
    if (p + 46 + name_len + extra_len + comment_len > cd_end) fail_byte(name, p, "truncated ZIP central directory entry");
    std::string member(b.substr(p + 46, name_len));
    read_zip64_extra(b.substr(p + 46 + name_len, extra_len), usize, csize, offset, p, name);
    const std::string where = name + ": member " + quote(member);
    if (flags & 1) fail_file(where, "encrypted ZIP members are not supported");
    if (method != 0) {
      fail_file(where, "ZIP compression method " + std::to_string(method) + (method == 8 ? " (deflate)" : "") +
                           " is not supported (OMF members are stored)");
    }
    if (csize != usize) fail_file(where, "a stored member whose sizes differ");
    if (offset > b.size() || b.size() - offset < 30 || u32(b, static_cast<std::size_t>(offset)) != kLocalSig)
      fail_file(where, "its local header is missing or outside the file");
    const auto lo = static_cast<std::size_t>(offset);
    const std::size_t data = lo + 30 + u16(b, lo + 26) + u16(b, lo + 28);
    if (data > b.size() || b.size() - data < csize) fail_file(where, "its data runs past the end of the file");
    const std::string_view bytes = b.substr(data, static_cast<std::size_t>(csize));
    // Stored members carry no other check: a damaged byte would otherwise pass as data.
    if (check_crc && crc32_of(bytes) != crc) fail_file(where, "CRC-32 mismatch (the member is damaged)");
    members.push_back({std::move(member), bytes});
    p += 46 + std::size_t{name_len} + extra_len + comment_len;
  }
  return members;
}

std::string write_zip(const std::vector<ZipInput>& members, std::string_view comment) {
  std::string out, central;
  constexpr uint16_t kTime = 0, kDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01 00:00:00
  for (const ZipInput& m : members) {
    if (out.size() > 0xffffffffu - 30 - m.name.size() - m.data.size() || m.name.size() > 0xffff)
      throw InvalidInput("cannot write an OMF archive above 4 GiB");
    const auto offset = static_cast<uint32_t>(out.size());
    const uint32_t crc = crc32_of(m.data);
    const auto size = static_cast<uint32_t>(m.data.size());
    const auto nlen = static_cast<uint16_t>(m.name.size());
    put32(out, kLocalSig);
    put16(out, 20);  // version needed: 2.0
    put16(out, 0);   // flags
    put16(out, 0);   // stored
    put16(out, kTime);
    put16(out, kDate);
    put32(out, crc);
    put32(out, size);
    put32(out, size);
    put16(out, nlen);
    put16(out, 0);
    out += m.name;
    out += m.data;
    put32(central, kCentralSig);
    put16(central, 20);  // made by: MS-DOS attributes, version 2.0
    put16(central, 20);
    put16(central, 0);
    put16(central, 0);
    put16(central, kTime);
    put16(central, kDate);
    put32(central, crc);
    put32(central, size);
    put32(central, size);
    put16(central, nlen);
    put16(central, 0);  // extra
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0);  // external attributes
    put32(central, offset);
    central += m.name;
  }
  if (out.size() + central.size() > 0xffffffffu || members.size() > 0xffff || comment.size() > 0xffff)
    throw InvalidInput("cannot write an OMF archive above 4 GiB");
  const auto cd_offset = static_cast<uint32_t>(out.size());
  out += central;
  put32(out, kEndSig);
  put16(out, 0);
  put16(out, 0);
  put16(out, static_cast<uint16_t>(members.size()));
  put16(out, static_cast<uint16_t>(members.size()));
  put32(out, static_cast<uint32_t>(central.size()));
  put32(out, cd_offset);
  put16(out, static_cast<uint16_t>(comment.size()));
  out += comment;
  return out;
}

std::string inflate_stream(std::string_view in, bool gzip, std::size_t max_out, const std::string& name) {
  z_stream z{};
  if (inflateInit2(&z, gzip ? 16 + MAX_WBITS : MAX_WBITS) != Z_OK) throw InvalidInput(name + ": zlib init failed");
  std::string out;
  std::array<char, 1 << 16> chunk{};
  std::size_t fed = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (z.avail_in == 0 && fed < in.size()) {
      const std::size_t n = std::min<std::size_t>(in.size() - fed, 1u << 30);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + fed));
      z.avail_in = static_cast<uInt>(n);
      fed += n;
    }
    z.next_out = reinterpret_cast<Bytef*>(chunk.data());
    z.avail_out = static_cast<uInt>(chunk.size());
    rc = inflate(&z, Z_NO_FLUSH);
    const std::size_t got = chunk.size() - z.avail_out;
    if (rc != Z_OK && rc != Z_STREAM_END && !(rc == Z_BUF_ERROR && got > 0)) {
      inflateEnd(&z);
      fail_file(name, std::string(gzip ? "corrupt gzip stream" : "corrupt zlib stream") +
                          (rc == Z_BUF_ERROR ? " (truncated)" : ""));
    }
    if (out.size() + got > max_out) {
      inflateEnd(&z);
      fail_file(name, "compressed data inflates beyond " + std::to_string(max_out) + " bytes");
    }
    out.append(chunk.data(), got);
    if (rc != Z_STREAM_END && got == 0 && z.avail_in == 0 && fed == in.size()) {
      inflateEnd(&z);
      fail_file(name, std::string(gzip ? "truncated gzip stream" : "truncated zlib stream"));
    }
  }
  inflateEnd(&z);
  return out;
}

std::string gzip_stream(std::string_view in) {
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  gz_header header{};
  header.os = 255;  // unknown: the same bytes on every system
  deflateSetHeader(&z, &header);
  std::string out;
  out.resize(deflateBound(&z, static_cast<uLong>(in.size())) + 64);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

}  // namespace lode::io::detail
