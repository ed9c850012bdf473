// SPDX-License-Identifier: Apache-2.0
#pragma once
// Little-endian field writer and reader over a slab header's bytes, so that a header reads the
// same on every target. Both walk one field order (see fields() in slab_header.cpp and
// slab_accuracy.cpp), from a starting offset.
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace drr::le {

inline void put_u64(unsigned char *out, std::uint64_t x) {
    for (int i = 0; i < 8; ++i) out[i] = static_cast<unsigned char>(x >> (8 * i));
}
inline void put_u32(unsigned char *out, std::uint32_t x) {
    for (int i = 0; i < 4; ++i) out[i] = static_cast<unsigned char>(x >> (8 * i));
}
inline std::uint64_t get_u64(const unsigned char *in) {
    std::uint64_t x = 0;
    for (int i = 7; i >= 0; --i) x = (x << 8) | in[i];
    return x;
}
inline std::uint32_t get_u32(const unsigned char *in) {
    std::uint32_t x = 0;
    for (int i = 3; i >= 0; --i) x = (x << 8) | in[i];
    return x;
}

class Writer {
public:
    Writer(unsigned char *out, std::size_t at) : out_(out), at_(at) {}
    void u64(std::uint64_t x) {
        put_u64(out_ + at_, x);
        at_ += 8;
    }
    void u32(std::uint32_t x) {
        put_u32(out_ + at_, x);
        at_ += 4;
    }
    void i32(const int &x) { u32(static_cast<std::uint32_t>(x)); }
    void f64(const double &x) {
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        u64(bits);
    }
    void word(const std::uint64_t &x) { u64(x); }
    void word(const std::uint32_t &x) { u32(x); }
    std::size_t at() const { return at_; }

private:
    unsigned char *out_;
    std::size_t at_;
};

class Reader {
public:
    Reader(const unsigned char *in, std::size_t at) : in_(in), at_(at) {}
    std::uint64_t u64() {
        const std::uint64_t x = get_u64(in_ + at_);
        at_ += 8;
        return x;
    }
    std::uint32_t u32() {
        const std::uint32_t x = get_u32(in_ + at_);
        at_ += 4;
        return x;
    }
    void i32(int &x) { x = static_cast<int>(static_cast<std::int32_t>(u32())); }
    void f64(double &x) {
        const std::uint64_t bits = u64();
        std::memcpy(&x, &bits, sizeof x);
    }
    void word(std::uint64_t &x) { x = u64(); }
    void word(std::uint32_t &x) { x = u32(); }
    std::size_t at() const { return at_; }

private:
    const unsigned char *in_;
    std::size_t at_;
};

}  // namespace drr::le
