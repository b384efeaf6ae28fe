// png.hpp - 8-bit images and PNG files (libpng) for renders and plots.
//
// Renders of decoded meshes are compared with renders of the full-rate mesh
// and shown in the README; both need one plain image type and a lossless
// file format that every viewer reads.
#ifndef SRMESH_PNG_HPP
#define SRMESH_PNG_HPP

#include <cstdint>
#include <string>
#include <vector>

namespace srm {

// Row-major 8-bit pixels, top row first, `channels` bytes a pixel: 1 for
// grey, 3 for RGB. `coverage` is empty, or one byte a pixel, 1 where a
// rendered object covers the pixel and 0 on the background; PNG files do not
// keep it.
struct Image {
    int width = 0, height = 0, channels = 1;
    std::vector<uint8_t> pixels;
    std::vector<uint8_t> coverage;

    Image() = default;
    // Filled with `value` in every channel; no coverage.
    Image(int w, int h, int c, uint8_t value = 0);
    uint8_t *at(int x, int y) { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)]; }
    const uint8_t *at(int x, int y) const {
        return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)];
    }
};

// The image as RGB (grey repeated in the three channels); coverage kept.
Image to_rgb(const Image &img);

// PNG bytes of a grey or RGB image; the same image always gives the same
// bytes. Throws srm::Error for an empty image, a channel count other than 1
// or 3, or pixels of the wrong size.
std::vector<uint8_t> encode_png(const Image &img);
void write_png(const std::string &path, const Image &img);

// Decodes any PNG libpng reads: grey stays grey (1 channel), colour becomes
// RGB (3); alpha is composed over black, 16-bit samples are reduced to 8.
// Throws srm::Error with libpng's reason for a damaged file.
Image decode_png(const std::vector<uint8_t> &bytes);
Image read_png(const std::string &path);

}  // namespace srm

#endif  // SRMESH_PNG_HPP
