// render.hpp - a small software renderer for srm::Mesh, and image PSNR.
//
// The transmission results (the paper's Figs. 11-13) compare a mesh decoded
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
#ifndef SRMESH_RENDER_HPP
#define SRMESH_RENDER_HPP

#include <cstddef>
#include <vector>

#include "../srmesh.h"
#include "../srmesh_encoder.hpp"
#include "png.hpp"

namespace srm {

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

}  // namespace srm

#endif  // SRMESH_RENDER_HPP
