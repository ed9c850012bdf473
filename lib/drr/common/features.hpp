// SPDX-License-Identifier: Apache-2.0
#pragma once
// Which features this build of the library holds: CMake's DRR_WITH_SIDDON, DRR_WITH_TRILINEAR,
// DRR_WITH_LIGHTFIELD and DRR_WITH_REGISTRATION options, passed as 0/1 definitions
// (lib/CMakeLists.txt). Each feature is a folder beside this one (lib/features.cmake).
// A feature left out is not compiled at all: its source files are not in the build, the few calls
// into it from shared code sit in `if constexpr` branches on these constants (a discarded branch
// references nothing, so a stray call fails to link), and what the C API reaches of light fields
// and registration is answered by lightfield_off.cpp and registration_off.cpp with
// Status::unsupported. A configuration that asks for a feature left out is refused (check_config),
// so a method left out never reaches a kernel: drr_render() refuses it as not configured.
#include <cstdint>

#include "drr/common/types.hpp"

#if !defined(DRR_WITH_SIDDON) || !defined(DRR_WITH_TRILINEAR) || !defined(DRR_WITH_LIGHTFIELD) || \
    !defined(DRR_WITH_REGISTRATION)
#error "DRR_WITH_SIDDON, DRR_WITH_TRILINEAR, DRR_WITH_LIGHTFIELD and DRR_WITH_REGISTRATION must be defined (0 or 1)"
#endif

namespace drr {

inline constexpr bool with_siddon = DRR_WITH_SIDDON != 0;
inline constexpr bool with_trilinear = DRR_WITH_TRILINEAR != 0;
inline constexpr bool with_lightfield = DRR_WITH_LIGHTFIELD != 0;
inline constexpr bool with_registration = DRR_WITH_REGISTRATION != 0;

// The feature bits of this build (drr.h: drr_compiled_features()).
inline constexpr std::uint32_t compiled_features =
    (with_siddon ? feature_siddon : 0u) | (with_trilinear ? feature_trilinear : 0u) |
    (with_lightfield ? feature_lightfield : 0u) | (with_registration ? feature_registration : 0u);

static_assert(with_siddon || with_trilinear || with_lightfield, "a build needs at least one way to render");

}  // namespace drr
