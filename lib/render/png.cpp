// png.cpp - images and PNG files of srmesh_render.hpp.
//
// libpng's simplified API reports errors through return values instead of
// longjmp, which would skip the destructors of this C++ code.
#include "../srmesh_render.hpp"

#include <png.h>

#include <cstring>

#include "../srmesh_encoder.hpp"

namespace srm {

Image::Image(int w, int h, int c, uint8_t value) : width(w), height(h), channels(c) {
    if (w < 0 || h < 0 || (c != 1 && c != 3)) throw Error("an image needs a size >= 0 and 1 or 3 channels");
    pixels.assign(size_t(w) * size_t(h) * size_t(c), value);
}

Image to_rgb(const Image &img) {
    if (img.channels == 3) return img;
    Image out(img.width, img.height, 3);
    for (size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) out.pixels[3 * i + size_t(c)] = img.pixels[i];
    out.coverage = img.coverage;
    return out;
}

static void check_image(const Image &img) {
    if (img.width <= 0 || img.height <= 0) throw Error("cannot write an empty image as PNG");
    if (img.channels != 1 && img.channels != 3) throw Error("PNG output takes grey or RGB images");
    if (img.pixels.size() != size_t(img.width) * size_t(img.height) * size_t(img.channels))
        throw Error("image pixels do not match its size");
}

std::vector<uint8_t> encode_png(const Image &img) {
    check_image(img);
    png_image p;
    std::memset(&p, 0, sizeof p);
    p.version = PNG_IMAGE_VERSION;
    p.width = png_uint_32(img.width);
    p.height = png_uint_32(img.height);
    p.format = img.channels == 1 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
    png_alloc_size_t size = 0;
    if (!png_image_write_to_memory(&p, nullptr, &size, 0, img.pixels.data(), 0, nullptr))
        throw Error(std::string("PNG encoding failed: ") + p.message);
    std::vector<uint8_t> out(size);
    if (!png_image_write_to_memory(&p, out.data(), &size, 0, img.pixels.data(), 0, nullptr))
        throw Error(std::string("PNG encoding failed: ") + p.message);
    out.resize(size);
    return out;
}

void write_png(const std::string &path, const Image &img) { write_file(path, encode_png(img)); }

Image decode_png(const std::vector<uint8_t> &bytes) {
    png_image p;
    std::memset(&p, 0, sizeof p);
    p.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&p, bytes.data(), bytes.size()))
        throw Error(std::string("not a readable PNG: ") + p.message);
    const bool colour = (p.format & PNG_FORMAT_FLAG_COLOR) != 0;
    p.format = colour ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    if (p.width > 0x7FFF || p.height > 0x7FFF) {
        png_image_free(&p);
        throw Error("PNG too large (more than 32767 pixels a side)");
    }
    Image img(int(p.width), int(p.height), colour ? 3 : 1);
    png_color black = {0, 0, 0};
    if (!png_image_finish_read(&p, &black, img.pixels.data(), 0, nullptr))
        throw Error(std::string("damaged PNG: ") + p.message);  // finish_read frees on failure
    return img;
}

Image read_png(const std::string &path) { return decode_png(read_file(path)); }

}  // namespace srm
