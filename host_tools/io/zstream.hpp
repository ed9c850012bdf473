// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal to drr_io: zlib streaming in bounded chunks, so that a large volume is never held twice
// (compressed and raw) in full beyond what the caller asks for.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <string>

namespace drr::io::detail {

// Inflates a zlib (or gzip) stream of exactly in_bytes bytes, read from `in` in chunks, straight
// into out[0 .. out_bytes).
// path: the file the stream belongs to, for error messages.
// Returns only if the stream ends cleanly after exactly out_bytes of output and uses all in_bytes.
// Throws FileError for a truncated or corrupt stream, a stream that holds more or fewer than
// out_bytes bytes, or bytes after the end of the stream.
void inflate_exact(std::istream &in, std::uint64_t in_bytes, unsigned char *out, std::size_t out_bytes,
                   const std::string &path);

// Receives consecutive pieces of compressed output.
using ByteSink = std::function<void(const unsigned char *data, std::size_t n)>;

// Deflates data[0 .. n) into a zlib stream (the format ITK's MetaIO writes), handing the output to
// `sink` in pieces of at most 1 MiB.
// path: for error messages. Returns the total number of compressed bytes. Throws FileError if zlib
// fails; exceptions from the sink pass through.
std::uint64_t deflate_to(const unsigned char *data, std::size_t n, const ByteSink &sink, const std::string &path);

}  // namespace drr::io::detail
