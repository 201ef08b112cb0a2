#include "hexframe/io/vtu_data.h"

#include <vector>

#include "hexframe/util/error.h"

#ifdef HEXFRAME_HAVE_ZLIB
#include <zlib.h>
#endif

namespace hexframe {

namespace {

const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

#ifndef HEXFRAME_HAVE_ZLIB
[[noreturn]] void no_zlib(const std::string& where) {
  throw Error(where + ": zlib-compressed VTU needs a build with zlib");
}
#endif

}  // namespace

bool base64_decode(std::string_view text, std::string* out) {
  out->clear();
  out->reserve(text.size() / 4 * 3);
  char group[4];
  int n = 0;
  for (char c : text) {
    if (is_space(c)) continue;
    group[n++] = c;
    if (n < 4) continue;
    n = 0;
    int v[4];
    int pad = 0;
    for (int i = 0; i < 4; ++i) {
      if (group[i] == '=') {
        if (i < 2) return false;
        v[i] = 0;
        ++pad;
      } else {
        if (pad > 0) return false;  // data after '=' inside a group
        v[i] = base64_value(group[i]);
        if (v[i] < 0) return false;
      }
    }
    const unsigned bits = (v[0] << 18) | (v[1] << 12) | (v[2] << 6) | v[3];
    out->push_back(static_cast<char>((bits >> 16) & 0xff));
    if (pad < 2) out->push_back(static_cast<char>((bits >> 8) & 0xff));
    if (pad < 1) out->push_back(static_cast<char>(bits & 0xff));
  }
  return n == 0;
}

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned b = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(b >> 18) & 63];
    out += kAlphabet[(b >> 12) & 63];
    out += kAlphabet[(b >> 6) & 63];
    out += kAlphabet[b & 63];
  }
  if (i < bytes.size()) {
    unsigned b = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) b |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(b >> 18) & 63];
    out += kAlphabet[(b >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(b >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::uint64_t vtu_word(const char* p, int size, bool little_endian) {
  std::uint64_t u = 0;
  for (int i = 0; i < size; ++i) {
    const int k = little_endian ? size - 1 - i : i;
    u = (u << 8) | static_cast<unsigned char>(p[k]);
  }
  return u;
}

void vtu_put_word(std::string& out, std::uint64_t value, int size, bool little_endian) {
  for (int i = 0; i < size; ++i) {
    const int shift = little_endian ? 8 * i : 8 * (size - 1 - i);
    out += static_cast<char>((value >> shift) & 0xff);
  }
}

bool vtu_have_zlib() {
#ifdef HEXFRAME_HAVE_ZLIB
  return true;
#else
  return false;
#endif
}

namespace {

// The header of a compressed block: nblocks blocks of bs bytes inflated (the
// last one `last`, 0: bs), csize[i] bytes each compressed; the compressed
// data start at `at`. Checked against the size of `block`.
struct CompressedHeader {
  std::uint64_t nblocks = 0, bs = 0, last = 0, total = 0, out_size = 0;
  std::vector<std::uint64_t> csize;
  std::size_t at = 0;
};

CompressedHeader compressed_header(std::string_view block, const VtuBlockFormat& f, const std::string& where) {
  const std::size_t hs = static_cast<std::size_t>(f.header_bytes);
  auto word = [&](std::size_t i) { return vtu_word(block.data() + i * hs, f.header_bytes, f.little_endian); };
  if (block.size() < 3 * hs) throw Error(where + ": the data ends inside the compressed block header");
  CompressedHeader h;
  h.nblocks = word(0);
  h.bs = word(1);
  h.last = word(2);
  if (h.nblocks > (block.size() - 3 * hs) / hs)
    throw Error(where + ": the compressed header declares " + std::to_string(h.nblocks) +
                " blocks, more than the data can hold");
  h.at = (3 + static_cast<std::size_t>(h.nblocks)) * hs;
  h.csize.resize(static_cast<std::size_t>(h.nblocks));
  for (std::size_t i = 0; i < h.nblocks; ++i) {
    h.csize[i] = word(3 + i);
    if (h.csize[i] > block.size() - h.at || h.total > block.size() - h.at - h.csize[i])
      throw Error(where + ": compressed block " + std::to_string(i) + " runs past the end of the data");
    h.total += h.csize[i];
  }
  if (h.nblocks > 0 && (h.bs == 0 || h.last > h.bs || h.bs > (std::uint64_t{1} << 40) ||
                        h.nblocks - 1 > (std::uint64_t{1} << 62) / h.bs))
    throw Error(where + ": bad compressed block sizes");
  // Decompressed size bound: zlib cannot expand by more than ~1032x.
  h.out_size = h.nblocks == 0 ? 0 : (h.nblocks - 1) * h.bs + (h.last ? h.last : h.bs);
  if (h.nblocks > 0 && h.out_size / 1100 > h.total + 1)
    throw Error(where + ": compressed blocks declare " + std::to_string(h.out_size) +
                " bytes, more than their " + std::to_string(h.total) + " bytes can inflate to");
  return h;
}

#ifdef HEXFRAME_HAVE_ZLIB
// The blocks of `h` inflated, one after the other; *used = the bytes read.
std::string inflate_blocks(std::string_view block, const CompressedHeader& h, const std::string& where,
                           std::size_t* used) {
  std::string out(static_cast<std::size_t>(h.out_size), '\0');
  std::size_t o = 0, at = h.at;
  for (std::size_t i = 0; i < h.nblocks; ++i) {
    const std::uint64_t expect = (i + 1 == h.nblocks && h.last) ? h.last : h.bs;
    if (expect > out.size() - o) throw Error(where + ": bad compressed block sizes");
    uLongf got = static_cast<uLongf>(expect);
    const int rc = uncompress(reinterpret_cast<Bytef*>(&out[o]), &got,
                              reinterpret_cast<const Bytef*>(block.data() + at), static_cast<uLong>(h.csize[i]));
    if (rc != Z_OK || got != expect)
      throw Error(where + ": compressed block " + std::to_string(i) + " does not inflate to " +
                  std::to_string(expect) + " bytes (zlib: " +
                  (rc == Z_OK ? "size differs" : rc == Z_BUF_ERROR ? "data too long or cut" : "corrupt data") + ")");
    o += static_cast<std::size_t>(expect);
    at += static_cast<std::size_t>(h.csize[i]);
  }
  *used = at;
  return out;
}
#endif

}  // namespace

std::string vtu_block_decode(std::string_view block, const VtuBlockFormat& f, const std::string& where,
                             std::size_t* used) {
  const std::size_t hs = static_cast<std::size_t>(f.header_bytes);
  if (!f.compressed) {
    if (block.size() < hs) throw Error(where + ": the data ends inside the block header");
    const std::uint64_t n = vtu_word(block.data(), f.header_bytes, f.little_endian);
    if (n > block.size() - hs)
      throw Error(where + ": the block declares " + std::to_string(n) + " bytes, but only " +
                  std::to_string(block.size() - hs) + " follow");
    *used = hs + static_cast<std::size_t>(n);
    return std::string(block.substr(hs, static_cast<std::size_t>(n)));
  }
  const CompressedHeader h = compressed_header(block, f, where);
  if (h.nblocks == 0) {
    *used = h.at;
    return std::string();
  }
#ifdef HEXFRAME_HAVE_ZLIB
  return inflate_blocks(block, h, where, used);
#else
  no_zlib(where);
#endif
}

VtuEncoded vtu_block_encode(std::string_view data, const VtuBlockFormat& f, std::size_t block_size,
                            const std::string& where) {
  VtuEncoded e;
  if (!f.compressed) {
    vtu_put_word(e.header, data.size(), f.header_bytes, f.little_endian);
    e.data = std::string(data);
    return e;
  }
#ifdef HEXFRAME_HAVE_ZLIB
  if (block_size == 0) block_size = 32768;
  const std::size_t nblocks = (data.size() + block_size - 1) / block_size;
  std::vector<std::uint64_t> sizes;
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t n = std::min(block_size, data.size() - b * block_size);
    uLongf cap = compressBound(static_cast<uLong>(n));
    std::string c(cap, '\0');
    if (compress2(reinterpret_cast<Bytef*>(&c[0]), &cap, reinterpret_cast<const Bytef*>(data.data() + b * block_size),
                  static_cast<uLong>(n), 6) != Z_OK)
      throw Error(where + ": zlib could not compress the block");
    c.resize(cap);
    sizes.push_back(cap);
    e.data += c;
  }
  vtu_put_word(e.header, nblocks, f.header_bytes, f.little_endian);
  vtu_put_word(e.header, block_size, f.header_bytes, f.little_endian);
  vtu_put_word(e.header, data.size() % block_size, f.header_bytes, f.little_endian);
  for (std::uint64_t s : sizes) vtu_put_word(e.header, s, f.header_bytes, f.little_endian);
  return e;
#else
  (void)block_size;
  no_zlib(where);
#endif
}

}  // namespace hexframe
