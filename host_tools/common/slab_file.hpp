// SPDX-License-Identifier: Apache-2.0
#pragma once
// Slab files on the host: the header and payload as drr.h defines them (the library writes and
// checks the header), read whole into 64-byte aligned memory so that it can be attached as is.
#include <cstdint>
#include <memory>
#include <string>

#include "drr/drr.h"

namespace drr::tools {

// A slab file in memory, DRR_SLAB_ALIGNMENT aligned: header, then payload.
class SlabBlob {
public:
    explicit SlabBlob(std::size_t bytes);
    unsigned char *data() { return bytes_.get(); }
    const unsigned char *data() const { return bytes_.get(); }
    std::size_t size() const { return size_; }
    const unsigned char *payload() const { return bytes_.get() + DRR_SLAB_HEADER_BYTES; }

private:
    struct FreeAligned {
        void operator()(unsigned char *p) const;
    };
    std::unique_ptr<unsigned char, FreeAligned> bytes_;
    std::size_t size_;
};

// The header of a slab file (its first DRR_SLAB_HEADER_BYTES), checked by the library; throws
// std::runtime_error with the path and the status on failure.
drr_slab_info read_slab_header_file(const std::string &path);

// The whole file; the header is checked, the payload is not (drr_attach_slab() does that).
SlabBlob read_slab_file(const std::string &path, drr_slab_info *info);

// Writes header (with `accuracy` when given) and payload (info.payload_bytes bytes); fills in the
// payload checksum. Writes a temporary file next to `path` and renames it, so that a failed build
// leaves no half slab.
void write_slab_file(const std::string &path, drr_slab_info info, const void *payload,
                     const drr_slab_accuracy *accuracy = nullptr);

// A blob in memory as write_slab_file() would write it (checksum filled in): for attaching a
// slab without a file.
SlabBlob make_slab_blob(drr_slab_info info, const void *payload);

// The accuracy record of a slab file (poses 0: never measured); throws naming the path and the
// status when the header or the record is refused.
drr_slab_accuracy read_slab_accuracy_file(const std::string &path);

// Writes `accuracy` into the header of the slab file at `path`, in place (the payload stays).
void write_slab_accuracy_file(const std::string &path, const drr_slab_accuracy &accuracy);

class Session;

// Hands view `view`'s slab file to the session's context: borrowed as it lies in memory (keep the
// returned blob alive while it renders), or with `loaded` copied into the context in 1 MiB chunks,
// as a controller streams it from its storage.
SlabBlob attach_slab_file(const Session &session, bool loaded, int view, const std::string &path);

// One line per header field, for drr-slab --info.
std::string describe_slab(const drr_slab_info &info);

}  // namespace drr::tools
