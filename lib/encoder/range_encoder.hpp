// range_encoder.hpp - the encoder of the container's adaptive binary range
// coder (spec/container.md, section 3.2). The probability model is the
// decoder's own (lib/src/rangecoder.h), so the two cannot drift apart.
#ifndef SRMESH_RANGE_ENCODER_HPP
#define SRMESH_RANGE_ENCODER_HPP

#include <cstdint>
#include <vector>

extern "C" {
#include "../src/rangecoder.h"
}

namespace srm {

class RangeEncoder {
public:
    void bit(srm_prob &p, uint32_t b);
    void bit(srm_ctx &c, uint32_t b);     // a SPIHT context (srm_rc_ctx_bit)
    void bypass(uint32_t b);
    void uint(srm_uctx &c, uint32_t v);   // srm_rc_uint's code
    void uint_bypass(uint32_t v);         // srm_rc_uint_bypass's code
    void rice(uint32_t v, uint32_t r);    // srm_rc_rice's code of v around r
    void sint(srm_uctx &c, int32_t v);    // srm_rc_sint's code
    // Ends the stream: the shortest bytes that decode to every bit coded
    // (the decoder reads zeros past the end).
    std::vector<uint8_t> finish();
    double cost = 0;  // bits coded so far, ideally (-log2 of each bit's probability)
    // Renormalizing shifts so far: a decoder decides the next bit once it
    // has read the first 4 + shifts() bytes (section 7).
    uint64_t shifts() const { return shifts_; }

private:
    void code(uint32_t p0, uint32_t k, uint32_t b);
    void normalize();
    void shift_low();
    uint64_t shifts_ = 0;
    uint64_t low_ = 0;
    uint32_t range_ = 0xFFFFFFFFu;
    uint8_t cache_ = 0;
    uint64_t pending_ = 0;  // 0xFF bytes waiting for a carry
    bool first_ = true;     // the first byte out is always 0 and is not written
    std::vector<uint8_t> out_;
};

}  // namespace srm

#endif
