// SPDX-License-Identifier: Apache-2.0
// Sine and cosine of an angle in degrees, computed by the library itself so
// that every target gets the same bits: the C library's sin and cos differ in
// the last bit between targets and C libraries at some arguments (glibc's
// at 26.2 degrees on x86-64 without FMA against aarch64). The reduction is
// exact in degrees (multiples of 90 are exact in binary), so sin(90) is 1 and
// cos(90) is 0 exactly, and a fixed polynomial with only + and * (the project
// builds without contraction) does the rest. Within 2 ulp of the true value.
#ifndef DRR_COMMON_TRIG_HPP
#define DRR_COMMON_TRIG_HPP

namespace drr {

// sin and cos of `degrees` (any finite value; a NaN or an infinity gives NaNs).
void sin_cos_degrees(double degrees, double *sine, double *cosine);

}  // namespace drr

#endif
