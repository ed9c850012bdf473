// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal to drr_io: an open libtiff handle whose errors and warnings are captured instead of
// printed, and turned into FileError by fail().
#include <tiffio.h>

#include <cstdarg>

#include <string>

namespace drr::io::detail {

class TiffFile {
public:
    // Opens path with libtiff; mode is "r" or "w". Throws FileError (with libtiff's message) if
    // libtiff cannot open it.
    TiffFile(const std::string &path, const char *mode);
    TiffFile(const TiffFile &) = delete;  // libtiff holds a pointer to this object
    TiffFile &operator=(const TiffFile &) = delete;
    ~TiffFile();

    TIFF *get() const { return tif_; }

    // Throws FileError "path: what (libtiff's first error message, if any)".
    [[noreturn]] void fail(const std::string &what) const;

    // Flushes and closes a file opened for writing; throws FileError if the flush fails.
    void close_written();

    // libtiff's first error message since the file was opened, or "".
    const char *error() const { return error_; }

private:
    static int on_error(TIFF *, void *self, const char *module, const char *fmt, va_list ap);
    static int on_warning(TIFF *, void *self, const char *module, const char *fmt, va_list ap);

    std::string path_;
    TIFF *tif_ = nullptr;
    // A fixed buffer: the handler runs inside libtiff (C code), where an allocation that throws
    // must not happen.
    char error_[512] = {};
};

}  // namespace drr::io::detail
