// SPDX-License-Identifier: Apache-2.0
// TiffFile: libtiff handles that report into exceptions (see tiff_file.hpp).
#include "io/tiff_file.hpp"

#include <cstdio>
#include <cstring>
#include <memory>

#include "io/file_error.hpp"

namespace drr::io::detail {

// Per-handle handlers (libtiff 4.5's TIFFOpenOptions) rather than TIFFSetErrorHandler: the global
// handlers would also silence, or catch, libtiff use elsewhere in the process.
int TiffFile::on_error(TIFF *, void *self, const char *module, const char *fmt, va_list ap) {
    auto *f = static_cast<TiffFile *>(self);
    // Keep the first message: later ones are usually consequences of it.
    if (f->error_[0] == '\0') {
        int n = 0;
        if (module && *module) n = std::snprintf(f->error_, sizeof f->error_, "%s: ", module);
        if (n < 0 || std::size_t(n) >= sizeof f->error_) n = 0;
        std::vsnprintf(f->error_ + n, sizeof f->error_ - std::size_t(n), fmt, ap);
    }
    return 1;  // handled: do not pass it on to the default handler, which prints to stderr
}

// Warnings (unknown tags and the like) do not stop a read or write; they are dropped so that
// libtiff does not print them.
int TiffFile::on_warning(TIFF *, void *, const char *, const char *, va_list) { return 1; }

TiffFile::TiffFile(const std::string &path, const char *mode) : path_(path) {
    std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions *)> opts(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
    if (!opts) throw FileError(path_, "out of memory");
    TIFFOpenOptionsSetErrorHandlerExtR(opts.get(), on_error, this);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.get(), on_warning, this);
    tif_ = TIFFOpenExt(path.c_str(), mode, opts.get());
    if (!tif_) fail(mode[0] == 'w' ? "cannot create TIFF" : "cannot open TIFF");
}

TiffFile::~TiffFile() {
    if (tif_) TIFFClose(tif_);
}

void TiffFile::fail(const std::string &what) const {
    if (error_[0] == '\0') throw FileError(path_, what);
    throw FileError(path_, what + " (" + error_ + ")");
}

void TiffFile::close_written() {
    // TIFFClose returns nothing, so the directory is flushed first to learn whether it worked.
    const bool ok = TIFFFlush(tif_) == 1;
    TIFFClose(tif_);
    tif_ = nullptr;
    if (!ok || error_[0] != '\0') fail("cannot write TIFF");
}

}  // namespace drr::io::detail
