// SPDX-License-Identifier: Apache-2.0
// zlib streaming helpers (see zstream.hpp).
#include "io/zstream.hpp"

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <vector>

#include "io/file_error.hpp"

namespace drr::io::detail {
namespace {

constexpr std::size_t chunk_bytes = std::size_t(1) << 20;
// zlib counts in uInt (32 bits): larger buffers are handed over in pieces of at most this.
constexpr std::size_t max_piece = std::size_t(1) << 30;

std::string zlib_message(const z_stream &zs, int ret) {
    if (zs.msg) return zs.msg;
    return "zlib error " + std::to_string(ret);
}

// Ends the stream however we leave the function.
struct InflateGuard {
    z_stream *zs;
    ~InflateGuard() { inflateEnd(zs); }
};
struct DeflateGuard {
    z_stream *zs;
    ~DeflateGuard() { deflateEnd(zs); }
};

}  // namespace

void inflate_exact(std::istream &in, std::uint64_t in_bytes, unsigned char *out, std::size_t out_bytes,
                   const std::string &path) {
    z_stream zs{};
    // 15 + 32: a 32 KiB window and automatic detection of a zlib or gzip wrapper, as MetaIO reads.
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw FileError(path, "cannot start zlib");
    InflateGuard guard{&zs};

    std::vector<unsigned char> buf(std::size_t(std::min<std::uint64_t>(chunk_bytes, std::max<std::uint64_t>(in_bytes, 1))));
    std::uint64_t in_left = in_bytes;
    std::size_t out_done = 0;  // bytes of `out` filled before the current output piece
    // Once `out` is full, inflate goes on into `spill`: any byte landing there means the stream
    // holds more data than DimSize allows.
    unsigned char spill[64];
    bool spilling = false;
    zs.next_out = out;
    zs.avail_out = 0;

    int ret = Z_OK;
    while (true) {
        if (zs.avail_in == 0 && in_left > 0) {
            const std::size_t want = std::size_t(std::min<std::uint64_t>(buf.size(), in_left));
            in.read(reinterpret_cast<char *>(buf.data()), std::streamsize(want));
            if (std::size_t(in.gcount()) != want)
                throw FileError(path, "truncated compressed data (read failed after " +
                                          std::to_string(in_bytes - in_left + std::uint64_t(in.gcount())) + " bytes)");
            in_left -= want;
            zs.next_in = buf.data();
            zs.avail_in = uInt(want);
        }
        if (zs.avail_out == 0) {
            if (!spilling) out_done = std::size_t(zs.next_out - out);
            if (!spilling && out_done < out_bytes) {
                zs.avail_out = uInt(std::min(out_bytes - out_done, max_piece));
            } else {
                spilling = true;
                zs.next_out = spill;
                zs.avail_out = sizeof spill;
            }
        }
        ret = inflate(&zs, Z_NO_FLUSH);
        if (spilling && zs.avail_out < sizeof spill)
            throw FileError(path, "too much data: the compressed stream holds more than the " +
                                      std::to_string(out_bytes) + " bytes DimSize and ElementType call for");
        if (ret == Z_STREAM_END) break;
        if (ret == Z_BUF_ERROR && zs.avail_in == 0 && in_left == 0)
            throw FileError(path, "truncated compressed data: the stream stops after " +
                                      std::to_string(std::size_t(zs.next_out - out)) + " of " +
                                      std::to_string(out_bytes) + " bytes");
        if (ret == Z_MEM_ERROR) throw FileError(path, "out of memory while decompressing");
        if (ret != Z_OK && ret != Z_BUF_ERROR)
            throw FileError(path, "corrupt compressed data (" + zlib_message(zs, ret) + ")");
    }

    const std::size_t produced = spilling ? out_bytes : std::size_t(zs.next_out - out);
    if (produced < out_bytes)
        throw FileError(path, "too little data: the compressed stream holds " + std::to_string(produced) +
                                  " bytes, DimSize and ElementType call for " + std::to_string(out_bytes));
    const std::uint64_t trailing = zs.avail_in + in_left;
    if (trailing > 0)
        throw FileError(path, "too much data: " + std::to_string(trailing) +
                                  " bytes follow the end of the compressed stream");
}

std::uint64_t deflate_to(const unsigned char *data, std::size_t n, const ByteSink &sink, const std::string &path) {
    z_stream zs{};
    if (deflateInit(&zs, Z_DEFAULT_COMPRESSION) != Z_OK) throw FileError(path, "cannot start zlib");
    DeflateGuard guard{&zs};

    std::vector<unsigned char> buf(chunk_bytes);
    std::size_t in_done = 0;
    std::uint64_t total = 0;
    int ret = Z_OK;
    while (ret != Z_STREAM_END) {
        if (zs.avail_in == 0 && in_done < n) {
            const std::size_t piece = std::min(n - in_done, max_piece);
            zs.next_in = const_cast<unsigned char *>(data + in_done);  // zlib does not write through it
            zs.avail_in = uInt(piece);
            in_done += piece;
        }
        const int flush = (in_done == n && zs.avail_in == 0) ? Z_FINISH : Z_NO_FLUSH;
        zs.next_out = buf.data();
        zs.avail_out = uInt(buf.size());
        ret = deflate(&zs, flush);
        if (ret == Z_STREAM_ERROR) throw FileError(path, "compression failed (" + zlib_message(zs, ret) + ")");
        const std::size_t got = buf.size() - zs.avail_out;
        if (got > 0) sink(buf.data(), got);
        total += got;
    }
    return total;
}

}  // namespace drr::io::detail
