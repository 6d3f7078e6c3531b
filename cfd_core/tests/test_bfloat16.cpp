// bfloat16.hpp: exact where 8 bits of mantissa hold the value, ties to even, relative error <= 2^-8.
#include "bfloat16.hpp"
#include "check.hpp"

using namespace cfd;
using namespace cfd::test;

int main() {
    const bool exact = to_bfloat16(1.0f) == 0x3F80 && to_bfloat16(-2.5f) == 0xC020 && from_bfloat16(0x3F80) == 1.0f;
    check(exact, "bfloat16 of 1 and -2.5 exact");
    const float tie_low = 1.0f + std::ldexp(1.0f, -8), tie_high = 1.0f + 3.0f * std::ldexp(1.0f, -8);
    check(to_bfloat16(tie_low) == 0x3F80 && to_bfloat16(tie_high) == 0x3F82, "bfloat16 ties round to even");
    double worst = 0.0;
    for (int k = 0; k < 20000; k++) {  // magnitudes 1e-30 .. 1e30, both signs
        const float x = (float)((k % 2 ? -1.0 : 1.0) * std::pow(10.0, -30.0 + 60.0 * k / 19999.0));
        worst = std::fmax(worst, std::fabs(from_bfloat16(to_bfloat16(x)) - x) / std::fabs(x));
    }
    check_below("bfloat16 relative rounding error <= 2^-8", worst, std::ldexp(1.0, -8));
    return summary();
}
