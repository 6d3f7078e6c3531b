// bfloat16.hpp: the upper half of an IEEE single (sign, 8-bit exponent, 7 bits of mantissa): a
// float's range at about three significant digits, widened back by a shift alone. Newton-Krylov's
// preconditioner stores its blocks this way (solver.cpp), halving the sweeps' memory traffic.
#pragma once

#include <cstdint>
#include <cstring>

namespace cfd {

// rounded to nearest, ties to even (a finite float; the relative error is at most 2^-8)
inline uint16_t to_bfloat16(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    bits += 0x7FFFu + ((bits >> 16) & 1u);
    return (uint16_t)(bits >> 16);
}

inline float from_bfloat16(uint16_t upper) {
    const uint32_t bits = (uint32_t)upper << 16;
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

}  // namespace cfd
