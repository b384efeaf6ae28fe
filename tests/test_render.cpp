// test_render.cpp - the software renderer, image PSNR, PNG files and plots
// (lib/srmesh_render.hpp, libsrmesh-render).
//
// Renders are checked against what geometry and the shading formula say
// they must be: a sphere's silhouette area, Blinn-Phong values computed here
// from the analytic normal, a cube face's exact pixel count, the 1/d^2 law of
// perspective, occlusion; then the PSNR's two ends, PNG round trips, a plot
// and determinism.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

#include "srmesh_render.hpp"
#include "srmesh_encoder.hpp"

// cmocka last: its macros (fail, skip) would clash with the C++ headers.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

#include "checks.hpp"

namespace {


template <class F>
bool throws(F f) {
    try {
        f();
    } catch (const srm::Error &) {
        return true;
    }
    return false;
}

const double kPi = 3.14159265358979323846;

// ---- meshes and helpers ---------------------------------------------------------

srm::Mesh translated(srm::Mesh m, double dx, double dy, double dz) {
    for (size_t i = 0; i < m.num_vertices(); ++i) {
        m.positions[3 * i] += float(dx);
        m.positions[3 * i + 1] += float(dy);
        m.positions[3 * i + 2] += float(dz);
    }
    return m;
}

// The unit cube [0,1]^3 with outward faces; shared corners (8 vertices) or
// each face with its own four (24), whose smooth normals are then the face's.
srm::Mesh cube(bool split) {
    static const int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    srm::Mesh m;
    auto corner = [](int v) { return std::vector<float>{float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)}; };
    if (!split)
        for (int v = 0; v < 8; ++v) {
            const std::vector<float> p = corner(v);
            m.positions.insert(m.positions.end(), p.begin(), p.end());
        }
    for (const auto &f : kFaces) {
        uint32_t q[4];
        for (int j = 0; j < 4; ++j) {
            if (split) {
                q[j] = uint32_t(m.num_vertices());
                const std::vector<float> p = corner(f[j]);
                m.positions.insert(m.positions.end(), p.begin(), p.end());
            } else {
                q[j] = uint32_t(f[j]);
            }
        }
        m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    }
    return m;
}

srm::Mesh triangle(const double a[3], const double b[3], const double c[3]) {
    srm::Mesh m;
    for (const double *p : {a, b, c})
        for (int i = 0; i < 3; ++i) m.positions.push_back(float(p[i]));
    m.indices = {0, 1, 2};
    return m;
}

srm::Mesh merged(const srm::Mesh &a, const srm::Mesh &b) {
    srm::Mesh m = a;
    const uint32_t n = uint32_t(a.num_vertices());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (uint32_t i : b.indices) m.indices.push_back(i + n);
    return m;
}

size_t covered(const srm::Image &img) {
    size_t n = 0;
    for (uint8_t c : img.coverage) n += c;
    return n;
}

// An orthographic camera along +z centred on the origin spanning `h` world
// units over the image height.
srm::Camera ortho(double h) {
    srm::Camera c;
    c.height = h;
    return c;
}

// Blinn-Phong as the paper writes it, clamped and rounded as the renderer
// documents; n, l, v unit vectors.
double blinn_phong(const double n[3], const double l[3], const double v[3], const srm::Material &k) {
    const double nl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
    double i = k.ia * k.ka;
    if (nl > 0) {
        double h[3] = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
        const double len = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        for (double &x : h) x /= len;
        const double nh = std::max(0.0, n[0] * h[0] + n[1] * h[1] + n[2] * h[2]);
        i += k.id * k.kd * nl + k.is * k.ks * std::pow(nh, k.m);
    }
    return 255 * std::min(1.0, i);
}

// ---- the tests ------------------------------------------------------------------

// An orthographic unit sphere 80 pixels in radius covers pi 80^2 pixels, and
// the rasterizer leaves no holes between its faces.
void sphere_area() {
    const srm::Mesh s = srm::make_icosphere(4);
    srm::RenderOptions o;
    o.width = o.height = 200;
    const srm::Image img = srm::render(s, ortho(2.5), o);
    const double expect = kPi * 80 * 80;
    EXPECT_NEAR(double(covered(img)), expect, 0.02 * expect);
    size_t holes = 0;
    for (int y = 1; y + 1 < img.height; ++y)
        for (int x = 1; x + 1 < img.width; ++x) {
            const size_t i = size_t(y) * size_t(img.width) + size_t(x);
            const double dx = x + 0.5 - 100, dy = y + 0.5 - 100;
            holes += dx * dx + dy * dy < 75.0 * 75.0 && !img.coverage[i];
        }
    EXPECT(holes == 0);
    // The fitted camera frames the same sphere with the margin around it:
    // height 2 / 0.9, so the radius is 90 pixels.
    const srm::Image fitted = srm::render(s, srm::Camera{}, o);
    EXPECT_NEAR(double(covered(fitted)), kPi * 90 * 90, 0.02 * kPi * 90 * 90);
}

// With the light along the view, the sphere's centre faces both: the shade
// is I_a k_a + I_d k_d + I_s k_s. Off the centre the analytic normal
// (x, y, sqrt(1 - x^2 - y^2)) gives the value the interpolated normals of a
// fine icosphere must come close to, for any light.
void sphere_shading() {
    const srm::Mesh s = srm::make_icosphere(4);
    srm::RenderOptions o;
    o.width = o.height = 201;  // odd: a pixel centre on the axis
    o.light[2] = 1;
    const srm::Camera cam = ortho(2.5);
    // The paper's material saturates there (0.2 + 0.8 + 1 = 2 > 1).
    EXPECT(int(srm::render(s, cam, o).at(100, 100)[0]) == 255);
    o.material.ka = 0.1;
    o.material.kd = 0.4;
    o.material.ks = 0.3;  // 0.1 + 0.4 + 0.3 = 0.8: 204
    EXPECT(int(srm::render(s, cam, o).at(100, 100)[0]) == 204);

    const double v[3] = {0, 0, 1};
    const double lights[2][3] = {{0, 0, 1}, {0.4, 0.5, 0.7}};
    for (const auto &lraw : lights) {
        const double len = std::sqrt(lraw[0] * lraw[0] + lraw[1] * lraw[1] + lraw[2] * lraw[2]);
        const double l[3] = {lraw[0] / len, lraw[1] / len, lraw[2] / len};
        for (int i = 0; i < 3; ++i) o.light[i] = l[i];
        for (const srm::Material &k : {srm::Material{}, o.material}) {
            srm::RenderOptions ok = o;
            ok.material = k;
            const srm::Image img = srm::render(s, cam, ok);
            double worst = 0;
            for (int py = 20; py <= 180; py += 16)
                for (int px = 20; px <= 180; px += 16) {
                    const double x = (px + 0.5 - 100.5) * 2.5 / 201, y = -(py + 0.5 - 100.5) * 2.5 / 201;
                    if (x * x + y * y > 0.8 * 0.8) continue;
                    const double n[3] = {x, y, std::sqrt(1 - x * x - y * y)};
                    worst = std::max(worst, std::abs(img.at(px, py)[0] - blinn_phong(n, l, v, k)));
                }
            EXPECT(worst <= 4);
        }
    }
}

// A cube seen face-on shows only its front face, 50 x 50 pixels here, in one
// shade: the front face's Blinn-Phong value. Flat shading gives that with
// shared corners; smooth shading gives it when each face has its own
// vertices.
void cube_face_on() {
    srm::Camera cam = ortho(2);
    cam.center[0] = cam.center[1] = cam.center[2] = 0.5;
    srm::RenderOptions o;
    o.width = o.height = 100;
    const double l[3] = {0.3 / std::sqrt(1.34), 0.4 / std::sqrt(1.34), 1 / std::sqrt(1.34)};
    for (int i = 0; i < 3; ++i) o.light[i] = l[i];
    const double n[3] = {0, 0, 1};
    const int expect = int(std::lround(blinn_phong(n, l, n, o.material)));
    for (int variant = 0; variant < 2; ++variant) {
        srm::RenderOptions ov = o;
        ov.flat = variant == 0;
        const srm::Image img = srm::render(cube(variant == 1), cam, ov);
        EXPECT(covered(img) == 2500);
        std::set<int> shades;
        for (size_t i = 0; i < img.coverage.size(); ++i)
            if (img.coverage[i]) shades.insert(img.pixels[i]);
        EXPECT(shades.size() == 1);
        EXPECT(!shades.empty() && *shades.begin() == expect);
        EXPECT(img.coverage[size_t(25) * 100 + 25] && img.coverage[size_t(74) * 100 + 74]);
        EXPECT(!img.coverage[size_t(24) * 100 + 25] && !img.coverage[size_t(25) * 100 + 75]);
    }
    // Smooth normals on shared corners lean towards the sides: not flat.
    srm::RenderOptions os = o;
    const srm::Image smooth = srm::render(cube(false), cam, os);
    std::set<int> shades;
    for (size_t i = 0; i < smooth.coverage.size(); ++i)
        if (smooth.coverage[i]) shades.insert(smooth.pixels[i]);
    EXPECT(shades.size() > 1);
}

// A small triangle in front of a big one hides it, whichever is drawn first;
// the image's top is +y and its right +x.
void depth_and_orientation() {
    const double a[3] = {-1, -1, 0}, b[3] = {1, -1, 0}, c[3] = {0, 1, 0};
    // In front (z = 0.5), tilted away from the light so it is darker.
    const double d[3] = {-0.2, -0.2, 0.5}, e[3] = {0.2, -0.2, 0.3}, f[3] = {0, 0.2, 0.5};
    const srm::Mesh big = triangle(a, b, c), small = triangle(d, e, f);
    srm::RenderOptions o;
    o.width = o.height = 101;
    o.light[2] = 1;
    o.flat = true;
    o.material.kd = 0.5;  // no saturation: 0.2 + 0.5 N.L, different for the two
    o.material.ks = 0;
    const srm::Camera cam = ortho(2.2);
    const srm::Image alone = srm::render(big, cam, o);
    for (const srm::Mesh &m : {merged(big, small), merged(small, big)}) {
        const srm::Image img = srm::render(m, cam, o);
        EXPECT(img.at(50, 50)[0] != alone.at(50, 50)[0]);    // the small one in the middle
        EXPECT(img.at(50, 80)[0] == alone.at(50, 80)[0]);    // the big one below it
        EXPECT(covered(img) == covered(alone));
    }
    // The small one alone must have the shade seen in the middle.
    const srm::Image s = srm::render(small, cam, o);
    EXPECT(s.at(50, 50)[0] == srm::render(merged(big, small), cam, o).at(50, 50)[0]);
    // Orientation: the apex (0, 1) is near the top row, +x vertex on the right.
    EXPECT(alone.coverage[size_t(6) * 101 + 50] && !alone.coverage[size_t(6) * 101 + 20]);
    EXPECT(alone.coverage[size_t(94) * 101 + 94] && alone.coverage[size_t(94) * 101 + 6]);
    const double g[3] = {0.5, -1, 0}, h[3] = {1, -1, 0}, k[3] = {1, -0.5, 0};  // lower right only
    const srm::Image corner = srm::render(triangle(g, h, k), cam, o);
    EXPECT(corner.coverage[size_t(90) * 101 + 90] && !corner.coverage[size_t(90) * 101 + 10] &&
           !corner.coverage[size_t(10) * 101 + 90]);
}

// Perspective: a sphere twice as far covers about a quarter of the pixels;
// exactly, a sphere of radius r at distance d on the axis projects to a
// disc of radius f r / sqrt(d^2 - r^2).
void perspective_distance() {
    const srm::Mesh s = srm::make_icosphere(4);
    srm::Camera cam;
    cam.perspective = true;
    cam.fov_y = 30 * kPi / 180;
    srm::RenderOptions o;
    o.width = o.height = 200;
    const size_t near = covered(srm::render(translated(s, 0, 0, -5), cam, o));
    const size_t far = covered(srm::render(translated(s, 0, 0, -10), cam, o));
    const double f = 100 / std::tan(cam.fov_y / 2);
    const double a5 = kPi * f * f / 24, a10 = kPi * f * f / 99;
    EXPECT_NEAR(double(near), a5, 0.02 * a5);
    EXPECT_NEAR(double(far), a10, 0.03 * a10);
    EXPECT_NEAR(double(far) / double(near), 0.25, 0.02);
    // Behind the eye: nothing; around the eye: clipped, no crash.
    EXPECT(covered(srm::render(translated(s, 0, 0, 5), cam, o)) == 0);
    const srm::Image inside = srm::render(srm::make_icosphere(2), cam, o);
    EXPECT(covered(inside) > 0);
    // Shared framing of several meshes in one call equals separate renders.
    const srm::Mesh m5 = translated(s, 0, 0, -5);
    const std::vector<srm::Image> both = srm::render_all({&m5, &m5}, cam, o);
    EXPECT(both.size() == 2 && both[0].pixels == both[1].pixels && covered(both[0]) == near);
}

// PSNR over object pixels: identical renders give infinity over the
// object's pixels, a moved vertex a finite value over the union.
void image_psnr() {
    const srm::Mesh s = srm::make_icosphere(3);
    srm::Mesh moved = s;
    moved.positions[3 * 5 + 2] += 0.3f;  // vertex 5, (0, 1, t) / |.|, faces the viewer
    moved.positions[3 * 5] += 0.2f;
    srm::RenderOptions o;
    o.width = o.height = 128;
    o.light[0] = o.light[1] = o.light[2] = 1;
    srm::Camera cam;
    cam.view[0] = 0.3;
    const std::vector<srm::Image> same = srm::render_all({&s, &s}, cam, o);
    const srm::ImageDifference d0 = srm::compare_images(same[0], same[1]);
    EXPECT(std::isinf(d0.psnr) && d0.mse == 0 && d0.pixels == covered(same[0]) && d0.pixels > 0);
    const std::vector<srm::Image> diff = srm::render_all({&s, &moved}, cam, o);
    const srm::ImageDifference d1 = srm::compare_images(diff[0], diff[1]);
    EXPECT(std::isfinite(d1.psnr) && d1.psnr > 0 && d1.mse > 0);
    EXPECT(d1.pixels >= covered(diff[0]) && d1.pixels >= covered(diff[1]));
    EXPECT(d1.pixels <= covered(diff[0]) + covered(diff[1]));
    // The formula on a hand-made pair: one pixel of two covered differs by 10.
    srm::Image a(2, 2, 1, 0), b(2, 2, 1, 0);
    a.coverage = {1, 0, 0, 0};
    b.coverage = {0, 1, 0, 0};
    b.pixels[1] = 10;
    const srm::ImageDifference d2 = srm::compare_images(a, b);
    EXPECT(d2.pixels == 2);
    EXPECT_NEAR(d2.mse, 50, 1e-12);
    EXPECT_NEAR(d2.psnr, 10 * std::log10(255.0 * 255 / 50), 1e-9);
    EXPECT(throws([&] { srm::compare_images(a, srm::Image(3, 2, 1)); }));
}

// PNG: what is written reads back the same, grey and RGB, in memory and
// through a file.
void png_round_trip() {
    srm::Image grey(37, 23, 1), rgb(19, 31, 3);
    for (size_t i = 0; i < grey.pixels.size(); ++i) grey.pixels[i] = uint8_t(i * 7 + i / 37);
    for (size_t i = 0; i < rgb.pixels.size(); ++i) rgb.pixels[i] = uint8_t(i * 13 + 5);
    for (const srm::Image *img : {&grey, &rgb}) {
        const srm::Image back = srm::decode_png(srm::encode_png(*img));
        EXPECT(back.width == img->width && back.height == img->height && back.channels == img->channels);
        EXPECT(back.pixels == img->pixels);
    }
    char path[] = "/tmp/srmesh-test-render-XXXXXX";
    const int fd = mkstemp(path);
    EXPECT(fd >= 0);
    if (fd >= 0) {
        close(fd);
        srm::write_png(path, rgb);
        const srm::Image back = srm::read_png(path);
        EXPECT(back.channels == 3 && back.pixels == rgb.pixels);
        std::remove(path);
    }
    EXPECT(throws([] { srm::decode_png({1, 2, 3, 4, 5, 6, 7, 8, 9}); }));
    EXPECT(throws([] { srm::encode_png(srm::Image()); }));
    std::vector<uint8_t> cut = srm::encode_png(grey);
    cut.resize(cut.size() / 2);
    EXPECT(throws([&] { srm::decode_png(cut); }));
}

// A plot has the size asked for, is not blank, and shows every series'
// colour; a contact sheet holds its images.
void plot_and_sheet() {
    srm::Series a{"view+light", {0.05, 0.1, 0.15, 0.2}, {24.5, 28.1, 30.2, 33.0}};
    srm::Series b{"uniform", {0.05, 0.1, 0.15, 0.2}, {22.0, 25.3, 27.7, 30.1}};
    srm::Series c{"gap", {1, 2, std::numeric_limits<double>::quiet_NaN(), 4}, {1, 2, 3, 4}};
    srm::PlotOptions po;
    po.title = "Image PSNR against budget";
    po.x_label = "budget (share of file)";
    po.y_label = "PSNR (dB)";
    const srm::Image p = srm::plot({a, b}, po);
    EXPECT(p.width == 800 && p.height == 500 && p.channels == 3);
    size_t ink = 0;
    std::set<uint32_t> colours;
    for (size_t i = 0; i + 2 < p.pixels.size(); i += 3) {
        const uint32_t rgb = uint32_t(p.pixels[i]) << 16 | uint32_t(p.pixels[i + 1]) << 8 | p.pixels[i + 2];
        ink += rgb != 0xFFFFFF;
        colours.insert(rgb);
    }
    EXPECT(ink > 5000 && ink < p.pixels.size() / 3 / 2);
    EXPECT(colours.count(0x1F77B4) && colours.count(0xD62728));  // the first two series
    const srm::Image back = srm::decode_png(srm::encode_png(p));
    EXPECT(back.width == 800 && back.height == 500 && back.pixels == p.pixels);
    srm::PlotOptions lp;
    lp.log_x = true;
    lp.width = 400;
    lp.height = 300;
    const srm::Image q = srm::plot({c, srm::Series{"", {0.5, 50}, {3, 1}}}, lp);
    EXPECT(q.width == 400 && q.height == 300);
    EXPECT(throws([] { srm::plot({srm::Series{"bad", {1, 2}, {1}}}, srm::PlotOptions{}); }));
    EXPECT(srm::plot({}, srm::PlotOptions{}).width == 800);  // empty: axes only
    // One point, a constant, and ranges at the ends of double.
    EXPECT(srm::plot({srm::Series{"one", {3}, {7}}}, srm::PlotOptions{}).height == 500);
    EXPECT(srm::plot({srm::Series{"wide", {-1e300, 1e300}, {1e-300, 1e300}}}, srm::PlotOptions{}).height == 500);
    EXPECT(srm::plot({srm::Series{"wide", {1e-300, 1e300}, {5, 5}}}, lp).height == 300);

    srm::SheetOptions so;
    so.gap = 10;
    const srm::Image sheet = srm::contact_sheet({srm::Image(50, 40, 1, 128), srm::Image(30, 60, 3, 7)},
                                                {"one", "two\nab"}, so);
    EXPECT(sheet.width == 10 + 2 * (50 + 10) && sheet.channels == 3);
    EXPECT(sheet.height == 10 + 60 + 2 * 9 * 2 + 5 + 10);
    EXPECT(sheet.at(10, 20)[0] == 128 && sheet.at(10 + 60 + 10, 10)[1] == 7);
}

// Same input, same bytes; bad input is refused.
void deterministic_and_checked() {
    const srm::Mesh s = srm::make_bumpy_sphere(3, 0.15f);
    srm::RenderOptions o;
    o.width = 160;
    o.height = 120;
    o.rgb = true;
    o.color[0] = 0.9;
    o.color[1] = 0.7;
    o.color[2] = 0.5;
    o.light[0] = -1;
    o.light[1] = 2;
    o.light[2] = 1;
    srm::Camera cam;
    cam.view[0] = 1;
    cam.view[1] = 0.5;
    const srm::Image a = srm::render(s, cam, o), b = srm::render(s, cam, o);
    EXPECT(a.pixels == b.pixels && a.coverage == b.coverage && a.channels == 3);
    EXPECT(srm::encode_png(a) == srm::encode_png(b));
    srm::Camera pc;
    pc.perspective = true;
    pc.eye[0] = 3;
    pc.eye[2] = 3;
    pc.forward[0] = -1;
    pc.forward[2] = -1;
    EXPECT(srm::render(s, pc, o).pixels == srm::render(s, pc, o).pixels);

    srm::Mesh bad = s;
    bad.indices[4] = uint32_t(s.num_vertices());
    EXPECT(throws([&] { srm::render(bad, cam, o); }));
    srm::Mesh nan = s;
    nan.positions[1] = std::numeric_limits<float>::quiet_NaN();
    EXPECT(throws([&] { srm::render(nan, cam, o); }));
    srm::Camera zero;
    zero.view[2] = 0;
    EXPECT(throws([&] { srm::render(s, zero, o); }));
    srm::Camera parallel = pc;
    parallel.up[0] = -1;
    parallel.up[1] = 0;
    parallel.up[2] = -1;
    EXPECT(throws([&] { srm::render(s, parallel, o); }));
    srm::RenderOptions big = o;
    big.width = 0;
    EXPECT(throws([&] { srm::render(s, cam, big); }));
    // An empty mesh renders as background.
    const srm::Image empty = srm::render(srm::Mesh{}, srm::Camera{}, o);
    EXPECT(covered(empty) == 0 && empty.pixels == std::vector<uint8_t>(empty.pixels.size(), 0));
}

// camera_from_view follows srm_view: zero material means the paper's.
void from_srm_view() {
    srm_view v{};
    v.view[0] = 1;
    v.light[1] = 2;
    srm::Camera cam;
    srm::RenderOptions o;
    o.material.ka = 0.5;
    srm::camera_from_view(v, &cam, &o);
    EXPECT(!cam.perspective && cam.view[0] == 1 && cam.view[2] == 0 && o.light[1] == 2);
    EXPECT(o.material.ka == 0.2 && o.material.m == 10);
    v.perspective = 1;
    v.eye[2] = 4;
    v.forward[2] = -1;
    v.up[1] = 1;
    v.fov_y = 1;
    v.aspect = 2;
    v.material = {1, 1, 1, 0.1f, 0.5f, 0.5f, 20};
    srm::camera_from_view(v, &cam, &o);
    EXPECT(cam.perspective && cam.eye[2] == 4 && cam.forward[2] == -1 && cam.fov_y == 1 && cam.aspect == 2);
    EXPECT_NEAR(o.material.ka, 0.1, 1e-7);
    EXPECT(o.material.m == 20);
}

void test_sphere_area(void **) { run(sphere_area); }
void test_sphere_shading(void **) { run(sphere_shading); }
void test_cube_face_on(void **) { run(cube_face_on); }
void test_depth_and_orientation(void **) { run(depth_and_orientation); }
void test_perspective_distance(void **) { run(perspective_distance); }
void test_image_psnr(void **) { run(image_psnr); }
void test_png_round_trip(void **) { run(png_round_trip); }
void test_plot_and_sheet(void **) { run(plot_and_sheet); }
void test_deterministic_and_checked(void **) { run(deterministic_and_checked); }
void test_from_srm_view(void **) { run(from_srm_view); }

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);  // e.g. "test_sphere*"
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_area),          cmocka_unit_test(test_sphere_shading),
        cmocka_unit_test(test_cube_face_on),         cmocka_unit_test(test_depth_and_orientation),
        cmocka_unit_test(test_perspective_distance), cmocka_unit_test(test_image_psnr),
        cmocka_unit_test(test_png_round_trip),       cmocka_unit_test(test_plot_and_sheet),
        cmocka_unit_test(test_deterministic_and_checked), cmocka_unit_test(test_from_srm_view),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
