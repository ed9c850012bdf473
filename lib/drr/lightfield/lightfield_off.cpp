// SPDX-License-Identifier: Apache-2.0
// A build without light fields (DRR_WITH_LIGHTFIELD=OFF): what the C API reaches of them answers
// Status::unsupported, as it does for a context configured without DRR_FEATURE_LIGHTFIELD. None of
// the light-field code is built (features.hpp); drr_slab_checksum() is refused in drr_api.cpp.
#include "drr/common/context.hpp"
#include "drr/lightfield/slab_accuracy.hpp"
#include "drr/lightfield/slab_header.hpp"
#include "drr/lightfield/slab_values.hpp"

namespace drr {

// As context_slab.cpp checks it: the output pointer before the feature.
Status Context::ct_fingerprint(std::uint64_t *out) const {
    return out == nullptr ? Status::argument : Status::unsupported;
}
Status Context::plan_slab(int, const SearchSpace &, const SlabSampling &, SlabValueType, SlabHeader *) const {
    return Status::unsupported;
}
Status Context::render_slab_slice(const SlabHeader &, int, int, float *, std::size_t) { return Status::unsupported; }
Status Context::attach_slab(int, const void *, std::size_t) { return Status::unsupported; }
Status Context::load_slab_begin(int, std::size_t) { return Status::unsupported; }
Status Context::load_slab_chunk(int, const void *, std::size_t) { return Status::unsupported; }
Status Context::load_slab_end(int) { return Status::unsupported; }
Status Context::detach_slab(int) { return Status::unsupported; }

Status write_slab_header(const SlabHeader &, unsigned char *) { return Status::unsupported; }
Status read_slab_header(const unsigned char *, std::size_t, SlabHeader *) { return Status::unsupported; }
Status read_slab_accuracy(const unsigned char *, SlabAccuracy *) { return Status::unsupported; }
Status write_slab_accuracy(const SlabAccuracy &, unsigned char *) { return Status::unsupported; }
Status encode_slab_values(const float *, std::size_t, SlabValueType, double, unsigned char *) {
    return Status::unsupported;
}

}  // namespace drr
