// range_encoder.cpp - see range_encoder.hpp.
#include "range_encoder.hpp"

#include <cmath>

#include "../srmesh_encoder.hpp"

namespace srm {

// Moves the top byte of low out, holding back runs of 0xFF until it is
// known whether a carry reaches them.
void RangeEncoder::shift_low() {
    if (low_ < 0xFF000000u || low_ >= 0x100000000u) {
        const uint8_t carry = uint8_t(low_ >> 32);
        if (!first_) out_.push_back(uint8_t(cache_ + carry));
        else if (carry) throw Error("internal: range coder carry into its first byte");
        first_ = false;
        for (; pending_; --pending_) out_.push_back(uint8_t(0xFF + carry));
        cache_ = uint8_t(low_ >> 24);
    } else {
        ++pending_;
    }
    low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::normalize() {
    while (range_ < (1u << 24)) {
        range_ <<= 8;
        ++shifts_;
        shift_low();
    }
}

void RangeEncoder::code(uint32_t p0, uint32_t k, uint32_t b) {
    const uint32_t bound = (range_ >> k) * p0;
    cost -= std::log2(b ? 1.0 - p0 / double(1u << k) : p0 / double(1u << k));
    if (b) {
        low_ += bound;
        range_ -= bound;
    } else {
        range_ = bound;
    }
    normalize();
}

void RangeEncoder::bit(srm_prob &p, uint32_t b) {
    code(p, SRM_PROB_BITS, b);
    srm_prob_update(&p, b);
}

void RangeEncoder::bit(srm_ctx &c, uint32_t b) {
    code(c.p, SRM_CTX_BITS, b);
    srm_ctx_update(&c, b);
}

void RangeEncoder::bypass(uint32_t b) {
    cost += 1;
    range_ >>= 1;
    if (b) low_ += range_;
    normalize();
}

void RangeEncoder::uint(srm_uctx &c, uint32_t v) {
    const uint64_t x = uint64_t(v) + 1;
    int k = 0;
    while ((x >> (k + 1)) != 0) ++k;
    for (int i = 0; i < k; ++i) bit(c.prefix[i < SRM_UCODE_PREFIX ? i : SRM_UCODE_PREFIX - 1], 1);
    bit(c.prefix[k < SRM_UCODE_PREFIX ? k : SRM_UCODE_PREFIX - 1], 0);
    for (int i = k - 1; i >= 0; --i) bypass(uint32_t(x >> i) & 1u);
}

void RangeEncoder::uint_bypass(uint32_t v) {
    const uint64_t x = uint64_t(v) + 1;
    int k = 0;
    while ((x >> (k + 1)) != 0) ++k;
    for (int i = 0; i < k; ++i) bypass(1);
    bypass(0);
    for (int i = k - 1; i >= 0; --i) bypass(uint32_t(x >> i) & 1u);
}

void RangeEncoder::rice(uint32_t v, uint32_t r) {
    const uint32_t k = srm_rice_k(r);
    uint_bypass(v >> k);
    for (uint32_t i = k; i-- > 0;) bypass((v >> i) & 1u);
}

void RangeEncoder::sint(srm_uctx &c, int32_t v) {
    uint(c, v >= 0 ? uint32_t(v) << 1 : (uint32_t(-(int64_t(v) + 1)) << 1) | 1u);
}

std::vector<uint8_t> RangeEncoder::finish() {
    // Any value in [low, low + range) decodes to the bits coded; take the
    // one with the most trailing zero bits, which are then left out.
    const uint64_t hi = low_ + range_ - 1;
    uint64_t v = low_;
    for (int k = 32; k >= 0; --k) {
        const uint64_t m = hi & ~((uint64_t(1) << k) - 1);
        if (m >= low_) {
            v = m;
            break;
        }
    }
    low_ = v;
    for (int i = 0; i < 5; ++i) shift_low();
    while (!out_.empty() && out_.back() == 0) out_.pop_back();
    std::vector<uint8_t> r;
    r.swap(out_);
    return r;
}

}  // namespace srm
