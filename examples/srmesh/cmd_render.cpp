// cmd_render.cpp - "srmesh render": a mesh, or what a container decodes to
// for a view, a light and a budget, as a PNG; with --compare, next to the
// full-rate mesh under the same camera, with the image PSNR between them
// (how the paper judges view- and light-dependent transmission).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "cli.hpp"
#include "srmesh_render.hpp"
#include "session.hpp"
#include "view_args.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh render (MESH | FILE.srm) -o OUT.png [options]\n"
    "\n"
    "Renders a mesh file, a generated mesh (--generate NAME) or a container:\n"
    "z-buffer, per-pixel Blinn-Phong shading with a directional light, grey\n"
    "levels by default. An orthographic view is fitted to the mesh's bounding\n"
    "box. A container is decoded from all its chunks, or from what --budget\n"
    "buys for the view and light given (chosen as 'srmesh select' does).\n"
    "\n"
    "options:\n"
    "  -o FILE.png      the image to write (required)\n"
    "  --size WxH       image size in pixels (default 512x512; with --camera and\n"
    "                   --aspect A and no --size, 512 wide and 512/A high)\n"
    "  --flat           face normals instead of interpolated vertex normals\n"
    "  --two-sided      light faces seen from behind as if they faced the viewer\n"
    "  --color R,G,B    RGB output, this object colour (each 0..1)\n"
    "  --generate NAME  a generated mesh (torus, icosphere, bumpy, field, box, random)\n"
    "\n"
    "for a container:\n"
    "  --budget BYTES   total bytes to use, head and chunks held included\n"
    "                   (default: everything)\n"
    "  --level L        rebuild at level L (default: the finest)\n"
    "  --compare        also render the full-rate mesh with the same camera, write\n"
    "                   both side by side and print the image PSNR over the pixels\n"
    "                   either covers\n"
    "\n"
    "The light defaults to the view direction (a headlight). The material\n"
    "(--material) shades the image as well as weighting the choice.\n"
    "\n";

static void parse_size(const std::string &s, int *w, int *h) {
    const size_t x = s.find('x');
    const std::string ws = x == std::string::npos ? "" : s.substr(0, x), hs = x == std::string::npos ? "" : s.substr(x + 1);
    char *end1 = nullptr, *end2 = nullptr;
    const long a = std::strtol(ws.c_str(), &end1, 10), b = std::strtol(hs.c_str(), &end2, 10);
    if (ws.empty() || hs.empty() || *end1 || *end2 || a < 1 || a > 16384 || b < 1 || b > 16384)
        throw UsageError("--size takes WxH, each 1..16384 (got '" + s + "')");
    *w = int(a);
    *h = int(b);
}

static void parse_color(const std::string &s, double rgb[3]) {
    std::stringstream in(s);
    std::string item;
    int n = 0;
    while (std::getline(in, item, ',')) {
        char *end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (n >= 3 || item.empty() || *end || !(v >= 0 && v <= 1)) n = 99;
        else rgb[n] = v;
        ++n;
    }
    if (n != 3) throw UsageError("--color takes three numbers in 0..1, comma-separated (got '" + s + "')");
}

// A container is whatever srm_read_header() does not call "not a
// container" (a damaged or short one then gets the container's own error).
static bool is_container(const std::string &path) {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char head[SRM_HEADER_MAX] = {0};
    const size_t n = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
    srm_info info;
    return n >= 4 && srm_read_header(head, n, &info) != SRM_E_MAGIC;
}

static std::string vec3(const float *v) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%g,%g,%g", double(v[0]), double(v[1]), double(v[2]));
    return buf;
}

static std::string with_commas(unsigned long long v) {
    std::string s = std::to_string(v);
    for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
    return s;
}

int cmd_render(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        std::fputs(kViewHelp, stdout);
        return 0;
    }
    const std::string out = args.value("-o", "");
    const std::string size_s = args.value("--size", ""), color_s = args.value("--color", "");
    const std::string budget_s = args.value("--budget", ""), have = args.value("--have", "");
    const long level = args.integer("--level", -1, 0, 8);
    const bool flat = args.has("--flat"), two_sided = args.has("--two-sided"), compare = args.has("--compare");
    const bool aspect_given = std::find(args.items.begin(), args.items.end(), "--aspect") != args.items.end();
    const bool generated = std::find(args.items.begin(), args.items.end(), "--generate") != args.items.end();
    srm_view view = parse_view(args);
    if (out.empty()) throw UsageError("give -o OUT.png");
    check_output(out);

    srm::RenderOptions opt;
    if (!size_s.empty()) parse_size(size_s, &opt.width, &opt.height);
    else if (view.perspective && aspect_given) opt.height = std::max(1, int(std::lround(opt.width / view.aspect)));
    if (view.perspective && !aspect_given) view.aspect = float(opt.width) / float(opt.height);
    opt.flat = flat;
    opt.two_sided = two_sided;
    if (!color_s.empty()) {
        parse_color(color_s, opt.color);
        opt.rgb = true;
    }
    srm::Camera cam;
    srm::camera_from_view(view, &cam, &opt);

    std::string label;
    srm::Mesh mesh, full_mesh;
    bool container = false;
    uint64_t used = 0, file_size = 0;
    uint32_t out_level = 0;
    double vertex_db = 0;
    if (generated) {
        mesh = input_mesh(args, &label);
    } else {
        const std::vector<std::string> pos = args.positional();
        if (pos.size() != 1) throw UsageError("give one mesh file or container, or --generate NAME");
        label = pos[0];
        container = is_container(pos[0]);
        if (!container) {
            mesh = srm::load_mesh(pos[0]);
        } else {
            Session s(pos[0], level < 0 ? 0xFFFFFFFFu : uint32_t(level));
            const srm_info &info = s.info();
            file_size = info.file_size;
            if (!have.empty()) {
                const State st = read_state(have, info.num_segments);
                s.feed_state(st.parts, st.held);
            }
            used = s.spend(budget_s, view);
            const srm_mesh m = s.reconstruct();
            out_level = m.level;
            mesh = Session::to_mesh(m);
            std::printf("decoded    level %u: %u vertices, %u faces\n", m.level, m.num_vertices, m.num_faces);
            std::printf("bytes      %llu of %llu (%.1f%%): head %llu, chunks %llu\n", (unsigned long long)used,
                        (unsigned long long)info.file_size, 100.0 * double(used) / double(info.file_size),
                        (unsigned long long)info.head_size, (unsigned long long)(used - info.head_size));
            if (compare) {
                Session full(pos[0], m.level);
                full.fetch_all();
                const srm_mesh ref = full.reconstruct();
                vertex_db = vertex_psnr(ref, m, nullptr);
                full_mesh = Session::to_mesh(ref);
            }
        }
    }
    if (!container) {
        if (compare) throw UsageError("--compare needs a container");
        if (!budget_s.empty() || !have.empty() || level >= 0)
            throw UsageError("--budget, --have and --level need a container");
        std::printf("mesh       %s: %zu vertices, %zu faces\n", label.c_str(), mesh.num_vertices(), mesh.num_faces());
    }

    static const char *modes[] = {"uniform", "view", "light"};
    const std::string light = view.light[0] || view.light[1] || view.light[2] ? vec3(view.light) : "headlight";
    if (view.perspective)
        std::printf("camera     perspective, eye %s, forward %s, fov %.1f deg; light %s; %dx%d\n", vec3(view.eye).c_str(),
                    vec3(view.forward).c_str(), double(view.fov_y) * 180 / 3.14159265358979, light.c_str(), opt.width,
                    opt.height);
    else
        std::printf("camera     orthographic, view %s; light %s; %dx%d\n",
                    view.view[0] || view.view[1] || view.view[2] ? vec3(view.view).c_str() : "0,0,1", light.c_str(),
                    opt.width, opt.height);

    std::vector<const srm::Mesh *> meshes{&mesh};
    if (compare) meshes.push_back(&full_mesh);
    const std::vector<srm::Image> images = srm::render_all(meshes, cam, opt);
    size_t covered = 0;
    for (uint8_t c : images[0].coverage) covered += c;
    std::printf("coverage   %s object pixels\n", with_commas(covered).c_str());
    if (!compare) {
        srm::write_png(out, images[0]);
    } else {
        const srm::ImageDifference d = srm::compare_images(images[0], images[1]);
        if (std::isinf(d.psnr))
            std::printf("image PSNR infinite (identical) over %s object pixels (either image)\n",
                        with_commas(d.pixels).c_str());
        else
            std::printf("image PSNR %.2f dB over %s object pixels (either image), MSE %.3g\n", d.psnr,
                        with_commas(d.pixels).c_str(), d.mse);
        if (std::isinf(vertex_db)) std::printf("vertex PSNR infinite (the full-rate mesh)\n");
        else std::printf("vertex PSNR %.2f dB against the full-rate mesh\n", vertex_db);
        char a[160], b[160], db[32] = "identical";
        if (!std::isinf(d.psnr)) std::snprintf(db, sizeof db, "PSNR %.2f dB", d.psnr);
        std::snprintf(a, sizeof a, "%s B of %s (%.1f%%), %s\nimage %s", with_commas(used).c_str(),
                      with_commas(file_size).c_str(), 100.0 * double(used) / double(file_size), modes[view.mode], db);
        std::snprintf(b, sizeof b, "full rate, level %u\n%s B", out_level, with_commas(file_size).c_str());
        srm::SheetOptions so;
        so.caption_scale = opt.width >= 360 ? 2 : 1;
        srm::write_png(out, srm::contact_sheet(images, {a, b}, so));
    }
    std::printf("written    %s\n", out.c_str());
    return 0;
}

}  // namespace cli
