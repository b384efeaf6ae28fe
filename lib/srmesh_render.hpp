// srmesh_render.hpp - images, PNG files, a software renderer and line plots
// for srm::Mesh: the host-side pictures of srmesh (renders of decoded
// meshes, image PSNR, the evaluation's figures). It is no part of encoding
// or decoding; link libsrmesh-render (and libpng) beside libsrmesh-encoder.
//
// Images. 8-bit images and PNG files (libpng) for renders and plots.
// Renders of decoded meshes are compared with renders of the full-rate mesh
// and shown in the README; both need one plain image type and a lossless
// file format that every viewer reads.
//
// The renderer, and image PSNR. The transmission results (the paper's Figs. 11-13) compare a mesh decoded
// from part of a container with the full-rate mesh as a viewer sees them:
// both rendered with the same camera and light, Blinn-Phong shaded, then
// compared pixel by pixel over the object. This renderer does that on the
// host with no GPU and no window, and gives the same bytes for the same
// input on every run: a z-buffer rasterizer in fixed-point screen
// coordinates (8 sub-pixel bits, a tie rule that gives each pixel on a
// shared edge to exactly one triangle), then one shading pass per pixel.
//
// Conventions are those of srm_view (srmesh.h):
// - orthographic: `view` is the direction from the object to the viewer;
//   the image is fitted to the bounding box of the mesh (or of several
//   meshes, so that they are framed identically);
// - perspective: a camera at `eye` looking along `forward` with `up`, a
//   vertical field of view `fov_y` (radians) and `aspect` = width / height.
//   Geometry closer than a near plane (1e-4 of the scene's bounding-box
//   diagonal from the eye) is clipped; there is no far plane.
// The light is directional: `light` points from the object to the light.
//
// Shading (the paper's Blinn-Phong model, per pixel):
//   I = I_a k_a + I_d k_d (N.L) + I_s k_s max(N.H, 0)^m   where N.L > 0,
//   I = I_a k_a                                             elsewhere,
// H = (L + V) / |L + V| (H = V when L = -V), V the unit vector to the viewer
// (`view` for orthographic, towards the eye per pixel for perspective), N the
// area-weighted vertex normals interpolated across the face and normalised
// (or the face normal with `flat`). Grey output is round(255 min(I, 1)); RGB
// multiplies the ambient and diffuse terms by `color`, the specular term is
// white. Faces are not culled; their normals are used as they are unless
// `two_sided` turns those of faces seen from behind towards the viewer.
//
// Plots. Line plots and contact sheets as images, with no plotting
// package: the evaluation writes its figures (PSNR against rate, the
// paper's Figs. 9 and 11-13) as PNG files from the same binary that
// measures them, and the README shows renders side by side.
//
// Text uses a built-in 5x7 pixel font (printable ASCII), drawn at an integer
// scale; characters outside it are drawn as '?'. Everything is drawn with
// integer pixel operations, so the same input gives the same image.
#ifndef SRMESH_RENDER_HPP
#define SRMESH_RENDER_HPP

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "srmesh.h"
#include "srmesh_encoder.hpp"

namespace srm {

// ---- images and PNG files -------------------------------------------------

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

// ---- the renderer -----------------------------------------------------------

// Light intensities and material; the defaults are the paper's.
struct Material {
    double ia = 1, id = 1, is = 1;
    double ka = 0.2, kd = 0.8, ks = 1, m = 10;
};

struct Camera {
    bool perspective = false;
    // Orthographic: direction from the object to the viewer, the world point
    // at the centre of the image and the world height the image spans (0:
    // not fitted yet; render() fits it to the mesh, see fit_camera).
    double view[3] = {0, 0, 1};
    double center[3] = {0, 0, 0};
    double height = 0;
    // Perspective.
    double eye[3] = {0, 0, 0};
    double forward[3] = {0, 0, -1};
    double fov_y = 0.78539816339744831;  // 45 degrees
    double aspect = 0;                   // width / height; 0: the image's
    // Both: which way is up on the image. An orthographic view parallel to
    // it uses +y instead when the view is mostly along z, else -z; for a
    // perspective camera it must not be parallel to forward.
    double up[3] = {0, 1, 0};
};

struct RenderOptions {
    int width = 512, height = 512;  // 1..16384 each
    Material material;
    double light[3] = {0, 0, 0};    // zero: a headlight (`view`, or -forward)
    bool flat = false;              // face normals instead of interpolated ones
    bool two_sided = false;         // faces seen from behind lit as if facing the viewer
    bool rgb = false;               // 3 channels instead of grey
    double color[3] = {1, 1, 1};    // RGB: ambient and diffuse colour
    uint8_t background[3] = {0, 0, 0};  // grey uses the first
    double margin = 0.05;           // orthographic fit: share of each side left empty, [0, 0.45]
};

// An orthographic camera with `center` and `height` set so that the bounding
// box of every mesh's vertices, seen along cam.view, fills the image of
// opt.width x opt.height less opt.margin on each side (centred). A
// perspective camera is returned unchanged. An empty set of meshes frames
// the unit cube around the origin.
Camera fit_camera(const Camera &cam, const std::vector<const Mesh *> &meshes, const RenderOptions &opt);

// Renders one mesh: grey or RGB pixels and the coverage mask. An
// orthographic camera with height 0 is fitted to this mesh first. Throws
// srm::Error for an index out of range, a non-finite position, a bad
// image size or a camera that does not make a view (zero vectors,
// up parallel to forward, fov_y outside (0, pi), aspect < 0).
Image render(const Mesh &mesh, const Camera &cam, const RenderOptions &opt);

// Renders each mesh into its own image with one camera; an orthographic
// camera with height 0 is fitted once to all of them together, so the same
// world point lands on the same pixel in every image.
std::vector<Image> render_all(const std::vector<const Mesh *> &meshes, const Camera &cam, const RenderOptions &opt);

// Sets *cam and the light and material of *opt from an srm_view: an
// orthographic view along `view` (zero: +z) or its perspective camera, its
// light (zero: a headlight), its material (all zero: the paper's values).
// The other fields of *cam and *opt are left as they are.
void camera_from_view(const srm_view &v, Camera *cam, RenderOptions *opt);

// Image PSNR over object pixels:
//   PSNR = 10 log10(255^2 / MSE),
// MSE the mean squared difference over every channel of the pixels covered
// by either image (the union of the coverage masks; an image without a mask
// counts as covering every pixel). `pixels` is the size of that union.
// Identical images, or an empty union, give MSE 0 and PSNR infinity.
// Throws srm::Error when the sizes or channel counts differ.
struct ImageDifference {
    double psnr = 0, mse = 0;
    size_t pixels = 0;
};
ImageDifference compare_images(const Image &a, const Image &b);

// Area-weighted vertex normals (the sum of the cross products of the faces
// around each vertex, normalised; zero for a vertex on no face of area).
std::vector<double> vertex_normals(const Mesh &mesh);

// ---- plots ------------------------------------------------------------------

// One named line: points (x[i], y[i]) joined in their order. Points with a
// non-finite coordinate (or x <= 0 on a log axis) are skipped and break the
// line there.
struct Series {
    std::string name;
    std::vector<double> x, y;
};

struct PlotOptions {
    int width = 800, height = 500;  // 200..8192 each
    std::string title, x_label, y_label;
    bool log_x = false;             // base-10 x axis
    // Axis ranges; NaN: from the data, widened to whole ticks (decades on a
    // log axis).
    static constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();
    double x_min = kAuto, x_max = kAuto, y_min = kAuto, y_max = kAuto;
    bool markers = true;            // a shape per series at each point
    bool grid = true;               // light lines at the ticks
    int font_scale = 2;             // 1..4: pixels per font pixel
    int line_width = 2;             // 1..8 pixels
};

// A line plot as an RGB image: title on top, axes with ticks and numeric
// labels, axis labels (y written upwards), the series in distinct colours
// and markers, and a legend in the corner of the plot area the data leaves
// most free. Throws srm::Error for sizes out of range, x and y of different
// lengths, or a range whose minimum is not below its maximum.
Image plot(const std::vector<Series> &series, const PlotOptions &opt);

// Width in pixels of one line of text at `scale` (6 scale per character,
// the last one's spacing included).
int text_width(const std::string &text, int scale);
// Draws one line of text with its top-left corner at (x, y), clipped to the
// image (grey images take rgb[0]). `upward` writes it from (x, y) upwards,
// rotated a quarter turn, (x, y) then being its bottom-left corner.
void draw_text(Image &img, int x, int y, const std::string &text, int scale, const uint8_t rgb[3],
               bool upward = false);

struct SheetOptions {
    int columns = 0;                    // 0: all in one row
    int gap = 12;                       // pixels between and around cells
    int caption_scale = 2;              // 1..4
    uint8_t background[3] = {255, 255, 255};
    uint8_t text[3] = {0, 0, 0};
};

// Images side by side in a grid, row by row, each centred in a cell as
// large as the largest image, its caption (lines split at '\n') centred
// under it. Grey images are turned to RGB. `captions` may be shorter than
// `images` (missing ones are empty). Throws srm::Error with no images.
Image contact_sheet(const std::vector<Image> &images, const std::vector<std::string> &captions,
                    const SheetOptions &opt);

}  // namespace srm

#endif  // SRMESH_RENDER_HPP
