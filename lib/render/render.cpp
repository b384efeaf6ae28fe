// render.cpp - the software renderer of srmesh_render.hpp.
//
// Two passes. Rasterization keeps, per pixel, the nearest face and its
// barycentric weights (perspective-correct); shading then runs once per
// covered pixel, so overdraw costs no lighting and the result does not
// depend on how faces overlap beyond which one is nearest.
#include "../srmesh_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace srm {

namespace {

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 v3(const double *p) { return {p[0], p[1], p[2]}; }
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
V3 unit(V3 a) {
    const double n = norm(a);
    return n > 0 ? (1 / n) * a : V3{};
}
bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

V3 position(const Mesh &m, uint32_t i) {
    return {double(m.positions[3 * size_t(i)]), double(m.positions[3 * size_t(i) + 1]),
            double(m.positions[3 * size_t(i) + 2])};
}

void check_mesh(const Mesh &m) {
    if (m.positions.size() % 3 || m.indices.size() % 3) throw Error("render: a mesh needs whole vertices and faces");
    for (float p : m.positions)
        if (!std::isfinite(p)) throw Error("render: a vertex position is not finite");
    const size_t n = m.num_vertices();
    for (uint32_t i : m.indices)
        if (i >= n) throw Error("render: a face uses vertex " + std::to_string(i) + " of " + std::to_string(n));
}

struct Box {
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    bool empty() const { return lo.x > hi.x; }
    void add(V3 p) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
};

Box bounds(const std::vector<const Mesh *> &meshes) {
    Box b;
    for (const Mesh *m : meshes)
        for (size_t i = 0; i < m->num_vertices(); ++i) b.add(position(*m, uint32_t(i)));
    if (b.empty()) b = Box{{-1, -1, -1}, {1, 1, 1}};
    return b;
}

// The camera resolved into an orthonormal frame and a projection.
struct Frame {
    bool perspective = false;
    V3 origin, right, up, back;  // back: towards the viewer
    double sx = 1, sy = 1;       // camera units to pixels (perspective: at depth 1)
    double near = 0;
    int width = 0, height = 0;
};

void orthographic_axes(const Camera &cam, V3 *back, V3 *right, V3 *up) {
    *back = unit(v3(cam.view));
    if (!finite(*back) || norm(*back) == 0) throw Error("render: the view direction must be a finite non-zero vector");
    V3 u = unit(v3(cam.up));
    if (!finite(u)) throw Error("render: the up vector must be finite");
    if (norm(u) == 0 || norm(cross(u, *back)) < 1e-6) u = std::abs(back->z) > 0.5 ? V3{0, 1, 0} : V3{0, 0, -1};
    *right = unit(cross(u, *back));
    *up = cross(*back, *right);
}

void check_options(const RenderOptions &opt) {
    if (opt.width < 1 || opt.width > 16384 || opt.height < 1 || opt.height > 16384)
        throw Error("render: the image size must be 1..16384 pixels each way");
    if (!(opt.margin >= 0 && opt.margin <= 0.45)) throw Error("render: the margin must be in [0, 0.45]");
    const Material &k = opt.material;
    for (double x : {k.ia, k.id, k.is, k.ka, k.kd, k.ks, k.m})
        if (!std::isfinite(x) || x < 0) throw Error("render: material values must be finite and >= 0");
    if (!finite(v3(opt.light)) || !finite(v3(opt.color))) throw Error("render: the light and colour must be finite");
}

Frame make_frame(const Camera &cam, const RenderOptions &opt, const Box &scene) {
    Frame f;
    f.width = opt.width;
    f.height = opt.height;
    f.perspective = cam.perspective;
    if (!cam.perspective) {
        orthographic_axes(cam, &f.back, &f.right, &f.up);
        if (!(cam.height > 0) || !std::isfinite(cam.height) || !finite(v3(cam.center)))
            throw Error("render: an orthographic camera needs a finite centre and a height > 0");
        f.origin = v3(cam.center);
        f.sx = f.sy = opt.height / cam.height;
        return f;
    }
    const V3 fw = unit(v3(cam.forward)), u = unit(v3(cam.up));
    if (!finite(fw) || norm(fw) == 0) throw Error("render: the camera's forward must be a finite non-zero vector");
    if (!finite(u) || norm(u) == 0 || norm(cross(u, fw)) < 1e-6)
        throw Error("render: the camera's up must be finite, non-zero and not parallel to forward");
    if (!finite(v3(cam.eye))) throw Error("render: the camera's eye must be finite");
    if (!(cam.fov_y > 0 && cam.fov_y < 3.14159265358979323846))
        throw Error("render: the field of view must be in (0, pi)");
    if (!(cam.aspect >= 0) || !std::isfinite(cam.aspect)) throw Error("render: the aspect must be >= 0");
    const double aspect = cam.aspect > 0 ? cam.aspect : double(opt.width) / opt.height;
    f.back = -1 * fw;
    f.right = unit(cross(u, f.back));
    f.up = cross(f.back, f.right);
    f.origin = v3(cam.eye);
    const double t = std::tan(cam.fov_y / 2);
    f.sx = opt.width / 2.0 / (t * aspect);
    f.sy = opt.height / 2.0 / t;
    const double diag = norm(scene.hi - scene.lo);
    f.near = diag > 0 ? 1e-4 * diag : 1e-6;
    return f;
}

// A vertex in clip space: X and Y in pixels times W (W = 1 orthographic,
// the depth in front of the eye for perspective), and its weights for the
// three corners of the face it came from.
struct ClipVertex {
    double X, Y, W;
    double b[3];
};

// Screen positions may go this many pixels beyond the image; with 8
// sub-pixel bits the edge functions stay well inside int64.
const double kGuard = 1 << 20;

// Sutherland-Hodgman against one plane a.(X, Y, W) + k >= 0. The crossing is
// always computed from the inside vertex, so the two faces sharing a clipped
// edge produce the same point.
int clip_plane(const ClipVertex *in, int n, ClipVertex *out, double ax, double ay, double aw, double k) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const ClipVertex &p = in[i], &q = in[(i + 1) % n];
        const double fp = ax * p.X + ay * p.Y + aw * p.W + k, fq = ax * q.X + ay * q.Y + aw * q.W + k;
        const bool ip = fp >= 0, iq = fq >= 0;
        if (ip) out[m++] = p;
        if (ip != iq) {
            const ClipVertex &a = ip ? p : q, &b = ip ? q : p;
            const double fa = ip ? fp : fq, fb = ip ? fq : fp;
            const double t = fa / (fa - fb);
            ClipVertex c;
            c.X = a.X + t * (b.X - a.X);
            c.Y = a.Y + t * (b.Y - a.Y);
            c.W = a.W + t * (b.W - a.W);
            for (int j = 0; j < 3; ++j) c.b[j] = a.b[j] + t * (b.b[j] - a.b[j]);
            out[m++] = c;
        }
    }
    return m;
}

// What rasterization leaves per pixel.
struct Fragment {
    double depth = std::numeric_limits<double>::infinity();
    uint32_t face = UINT32_MAX;
    double b[3] = {0, 0, 0};
};

struct ScreenVertex {
    int64_t x, y;  // 1/256 pixel
    double inv_w;
    const double *b;
};

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Whether pixel centres exactly on edge a->b belong to the face. The rule is
// antisymmetric in the edge's direction, and faces sharing an edge run it in
// opposite directions, so such a pixel is drawn once.
bool owns_edge(const ScreenVertex &a, const ScreenVertex &b) {
    const int64_t dx = b.x - a.x, dy = b.y - a.y;
    return dy > 0 || (dy == 0 && dx < 0);
}

void raster_triangle(ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, uint32_t face, const double depth[3],
                     const Frame &f, std::vector<Fragment> &frags) {
    auto edge = [](const ScreenVertex &a, const ScreenVertex &b, int64_t px, int64_t py) {
        return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
    };
    int64_t area = edge(v0, v1, v2.x, v2.y);
    if (area == 0) return;
    if (area < 0) {
        std::swap(v1, v2);
        area = -area;
    }
    const int64_t lo_x = std::min({v0.x, v1.x, v2.x}), hi_x = std::max({v0.x, v1.x, v2.x});
    const int64_t lo_y = std::min({v0.y, v1.y, v2.y}), hi_y = std::max({v0.y, v1.y, v2.y});
    // Pixel x's centre is at 256 x + 128.
    const int64_t x0 = std::max<int64_t>(0, -floor_div(-(lo_x - 128), 256));
    const int64_t x1 = std::min<int64_t>(f.width - 1, floor_div(hi_x - 128, 256));
    const int64_t y0 = std::max<int64_t>(0, -floor_div(-(lo_y - 128), 256));
    const int64_t y1 = std::min<int64_t>(f.height - 1, floor_div(hi_y - 128, 256));
    if (x0 > x1 || y0 > y1) return;
    const int64_t bias0 = owns_edge(v1, v2) ? 0 : 1, bias1 = owns_edge(v2, v0) ? 0 : 1,
                  bias2 = owns_edge(v0, v1) ? 0 : 1;
    const int64_t step0 = -(v2.y - v1.y) * 256, step1 = -(v0.y - v2.y) * 256, step2 = -(v1.y - v0.y) * 256;
    const double inv_area = 1.0 / double(area);
    for (int64_t y = y0; y <= y1; ++y) {
        const int64_t py = 256 * y + 128, px = 256 * x0 + 128;
        int64_t w0 = edge(v1, v2, px, py), w1 = edge(v2, v0, px, py), w2 = edge(v0, v1, px, py);
        for (int64_t x = x0; x <= x1; ++x, w0 += step0, w1 += step1, w2 += step2) {
            if (w0 < bias0 || w1 < bias1 || w2 < bias2) continue;
            // Screen-space weights, then perspective-correct face weights.
            const double q0 = double(w0) * inv_area * v0.inv_w, q1 = double(w1) * inv_area * v1.inv_w,
                         q2 = double(w2) * inv_area * v2.inv_w;
            const double inv_q = 1.0 / (q0 + q1 + q2);
            double b[3];
            for (int j = 0; j < 3; ++j) b[j] = (q0 * v0.b[j] + q1 * v1.b[j] + q2 * v2.b[j]) * inv_q;
            const double d = b[0] * depth[0] + b[1] * depth[1] + b[2] * depth[2];
            Fragment &fr = frags[size_t(y) * size_t(f.width) + size_t(x)];
            if (d < fr.depth) {
                fr.depth = d;
                fr.face = face;
                for (int j = 0; j < 3; ++j) fr.b[j] = b[j];
            }
        }
    }
}

void rasterize(const Mesh &m, const Frame &f, std::vector<Fragment> &frags) {
    const size_t nv = m.num_vertices();
    // Per vertex: camera coordinates and clip-space X, Y, W.
    std::vector<double> clip(4 * nv);
    for (size_t i = 0; i < nv; ++i) {
        const V3 d = position(m, uint32_t(i)) - f.origin;
        const double cx = dot(d, f.right), cy = dot(d, f.up), cz = dot(d, f.back);
        double *c = &clip[4 * i];
        if (f.perspective) {
            c[2] = -cz;  // W: depth in front of the eye
            c[0] = cx * f.sx;
            c[1] = cy * f.sy;
        } else {
            c[2] = 1;
            c[0] = cx * f.sx;
            c[1] = cy * f.sy;
        }
        c[3] = -cz;  // depth for the z-test, both projections
    }
    static const double kCorner[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    ClipVertex buf_a[16], buf_b[16];
    const double hw = f.width / 2.0, hh = f.height / 2.0;
    for (size_t face = 0; face < m.num_faces(); ++face) {
        const uint32_t *idx = &m.indices[3 * face];
        double depth[3];
        int n = 3;
        bool inside = true;
        for (int j = 0; j < 3; ++j) {
            const double *c = &clip[4 * size_t(idx[j])];
            buf_a[j] = {c[0], c[1], c[2], {kCorner[j][0], kCorner[j][1], kCorner[j][2]}};
            depth[j] = c[3];
            inside = inside && std::abs(c[0]) <= kGuard * c[2] && std::abs(c[1]) <= kGuard * c[2] &&
                     c[2] >= (f.perspective ? f.near : 1);
        }
        ClipVertex *poly = buf_a;
        if (!inside) {
            // Near plane (perspective) and the guard band on four sides.
            ClipVertex *other = buf_b;
            const double planes[5][4] = {
                {0, 0, 1, -(f.perspective ? f.near : 0)}, {-1, 0, kGuard, 0}, {1, 0, kGuard, 0},
                {0, -1, kGuard, 0}, {0, 1, kGuard, 0}};
            for (const auto &p : planes) {
                n = clip_plane(poly, n, other, p[0], p[1], p[2], p[3]);
                std::swap(poly, other);
                if (n < 3) break;
            }
            if (n < 3) continue;
        }
        ScreenVertex sv[16];
        for (int i = 0; i < n; ++i) {
            const ClipVertex &c = poly[i];
            const double inv_w = 1.0 / c.W;
            sv[i].x = std::llround((hw + c.X * inv_w) * 256);
            sv[i].y = std::llround((hh - c.Y * inv_w) * 256);
            sv[i].inv_w = inv_w;
            sv[i].b = c.b;
        }
        for (int i = 1; i + 1 < n; ++i) raster_triangle(sv[0], sv[i], sv[i + 1], uint32_t(face), depth, f, frags);
    }
}

uint8_t to_byte(double v) { return uint8_t(std::lround(255 * std::min(1.0, std::max(0.0, v)))); }

Image shade(const Mesh &m, const std::vector<double> &normals, const std::vector<Fragment> &frags, const Frame &f,
            const RenderOptions &opt) {
    const int channels = opt.rgb ? 3 : 1;
    Image img(f.width, f.height, channels);
    img.coverage.assign(size_t(f.width) * size_t(f.height), 0);
    for (size_t i = 0; i < frags.size(); ++i)
        for (int c = 0; c < channels; ++c) img.pixels[i * size_t(channels) + size_t(c)] = opt.background[c];
    const Material &k = opt.material;
    const V3 light = unit(v3(opt.light));
    const bool headlight = norm(light) == 0;
    for (size_t i = 0; i < frags.size(); ++i) {
        const Fragment &fr = frags[i];
        if (fr.face == UINT32_MAX) continue;
        const uint32_t *idx = &m.indices[3 * size_t(fr.face)];
        const V3 a = position(m, idx[0]), b = position(m, idx[1]), c = position(m, idx[2]);
        const V3 p = fr.b[0] * a + fr.b[1] * b + fr.b[2] * c;
        const V3 view = f.perspective ? unit(f.origin - p) : f.back;
        const V3 face_n = unit(cross(b - a, c - a));
        V3 n = face_n;
        if (!opt.flat) {
            V3 s{};
            for (int j = 0; j < 3; ++j) s = s + fr.b[j] * v3(&normals[3 * size_t(idx[j])]);
            if (norm(s) > 0) n = unit(s);
        }
        if (opt.two_sided && dot(face_n, view) < 0) n = -1 * n;
        const V3 l = headlight ? f.back : light;
        const double nl = dot(n, l);
        double diffuse = 0, specular = 0;
        if (nl > 0) {
            V3 h = l + view;
            h = norm(h) > 0 ? unit(h) : view;
            diffuse = k.id * k.kd * nl;
            specular = k.is * k.ks * std::pow(std::max(dot(n, h), 0.0), k.m);
        }
        const double ambient = k.ia * k.ka;
        img.coverage[i] = 1;
        if (channels == 1) {
            img.pixels[i] = to_byte(ambient + diffuse + specular);
        } else {
            for (int ch = 0; ch < 3; ++ch)
                img.pixels[3 * i + size_t(ch)] = to_byte((ambient + diffuse) * opt.color[ch] + specular);
        }
    }
    return img;
}

}  // namespace

std::vector<double> vertex_normals(const Mesh &mesh) {
    check_mesh(mesh);
    std::vector<double> n(3 * mesh.num_vertices(), 0.0);
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
        const uint32_t *idx = &mesh.indices[3 * f];
        const V3 a = position(mesh, idx[0]), b = position(mesh, idx[1]), c = position(mesh, idx[2]);
        const V3 w = cross(b - a, c - a);  // length twice the area: area weighting
        for (int j = 0; j < 3; ++j) {
            n[3 * size_t(idx[j])] += w.x;
            n[3 * size_t(idx[j]) + 1] += w.y;
            n[3 * size_t(idx[j]) + 2] += w.z;
        }
    }
    for (size_t i = 0; i < mesh.num_vertices(); ++i) {
        const V3 u = unit(v3(&n[3 * i]));
        n[3 * i] = u.x;
        n[3 * i + 1] = u.y;
        n[3 * i + 2] = u.z;
    }
    return n;
}

Camera fit_camera(const Camera &cam, const std::vector<const Mesh *> &meshes, const RenderOptions &opt) {
    if (cam.perspective) return cam;
    check_options(opt);
    V3 back, right, up;
    orthographic_axes(cam, &back, &right, &up);
    const Box b = bounds(meshes);
    const V3 centre = 0.5 * (b.lo + b.hi), half = 0.5 * (b.hi - b.lo);
    // A box is centrally symmetric, so its projection is centred on the
    // projection of its centre.
    auto extent = [&](V3 axis) {
        return std::abs(axis.x) * half.x + std::abs(axis.y) * half.y + std::abs(axis.z) * half.z;
    };
    const double hx = extent(right), hy = extent(up);
    double h = std::max(2 * hy, 2 * hx * opt.height / opt.width) / (1 - 2 * opt.margin);
    if (!(h > 0)) h = 1;  // a single point
    Camera out = cam;
    out.center[0] = centre.x;
    out.center[1] = centre.y;
    out.center[2] = centre.z;
    out.height = h;
    return out;
}

std::vector<Image> render_all(const std::vector<const Mesh *> &meshes, const Camera &cam, const RenderOptions &opt) {
    check_options(opt);
    for (const Mesh *m : meshes) check_mesh(*m);
    const Camera c = !cam.perspective && cam.height == 0 ? fit_camera(cam, meshes, opt) : cam;
    const Frame f = make_frame(c, opt, bounds(meshes));
    std::vector<Image> out;
    for (const Mesh *m : meshes) {
        std::vector<Fragment> frags(size_t(opt.width) * size_t(opt.height));
        rasterize(*m, f, frags);
        out.push_back(shade(*m, vertex_normals(*m), frags, f, opt));
    }
    return out;
}

Image render(const Mesh &mesh, const Camera &cam, const RenderOptions &opt) {
    std::vector<Image> v = render_all({&mesh}, cam, opt);
    return std::move(v[0]);
}

void camera_from_view(const srm_view &v, Camera *cam, RenderOptions *opt) {
    cam->perspective = v.perspective != 0;
    for (int i = 0; i < 3; ++i) {
        if (cam->perspective) {
            cam->eye[i] = v.eye[i];
            cam->forward[i] = v.forward[i];
            cam->up[i] = v.up[i];
        } else {
            cam->view[i] = v.view[i];
        }
        opt->light[i] = v.light[i];
    }
    if (!cam->perspective && v.view[0] == 0 && v.view[1] == 0 && v.view[2] == 0) {
        cam->view[0] = cam->view[1] = 0;
        cam->view[2] = 1;
    }
    if (cam->perspective) {
        cam->fov_y = v.fov_y;
        cam->aspect = v.aspect;
    }
    const srm_material &m = v.material;
    if (m.ia != 0 || m.id != 0 || m.is != 0 || m.ka != 0 || m.kd != 0 || m.ks != 0 || m.m != 0)
        opt->material = {m.ia, m.id, m.is, m.ka, m.kd, m.ks, m.m};
    else
        opt->material = Material{};
}

ImageDifference compare_images(const Image &a, const Image &b) {
    if (a.width != b.width || a.height != b.height || a.channels != b.channels)
        throw Error("compare_images: the images differ in size or channels");
    const size_t n = size_t(a.width) * size_t(a.height), ch = size_t(a.channels);
    if (a.pixels.size() != n * ch || b.pixels.size() != n * ch) throw Error("compare_images: pixels do not match sizes");
    if ((!a.coverage.empty() && a.coverage.size() != n) || (!b.coverage.empty() && b.coverage.size() != n))
        throw Error("compare_images: a coverage mask does not match its image");
    ImageDifference d;
    double sum = 0;
    for (size_t i = 0; i < n; ++i) {
        const bool covered = a.coverage.empty() || b.coverage.empty() || a.coverage[i] || b.coverage[i];
        if (!covered) continue;
        ++d.pixels;
        for (size_t c = 0; c < ch; ++c) {
            const double e = double(a.pixels[i * ch + c]) - double(b.pixels[i * ch + c]);
            sum += e * e;
        }
    }
    d.mse = d.pixels ? sum / double(d.pixels * ch) : 0;
    d.psnr = d.mse > 0 ? 10 * std::log10(255.0 * 255.0 / d.mse) : std::numeric_limits<double>::infinity();
    return d;
}

}  // namespace srm
