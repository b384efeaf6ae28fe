// test_inputs.cpp - reading mesh files as they come (srm::load_mesh), the
// errors it reports, and checks made before long work (srm::check_writable,
// srm::check_options, `srmesh encode` with an output it cannot write).
//
// Every file is small and written here, into a temporary directory: PLY in
// ASCII and both binary byte orders with float, double and integer
// coordinates, every list type, faces and triangle strips; OBJ with n-gons,
// negative indices, objects and groups; STL ASCII and binary; OFF with
// colours; glTF with several meshes, primitives and node transforms, and a
// Draco-compressed primitive.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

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

std::string g_dir;  // the temporary directory, made in main

std::string path_of(const std::string &name) { return g_dir + "/" + name; }

std::string write(const std::string &name, const std::string &bytes) {
    const std::string p = path_of(name);
    std::FILE *f = std::fopen(p.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot make " + p);
    std::fwrite(bytes.data(), 1, bytes.size(), f);
    std::fclose(f);
    return p;
}

bool exists(const std::string &p) {
    struct stat st;
    return stat(p.c_str(), &st) == 0;
}

// Names in a directory (no . and ..).
std::vector<std::string> listing(const std::string &dir) {
    std::vector<std::string> names;
    if (DIR *d = opendir(dir.c_str())) {
        while (dirent *e = readdir(d))
            if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) names.push_back(e->d_name);
        closedir(d);
    }
    return names;
}

struct Failure {
    bool thrown = false;
    srm::ErrorCode code = srm::ErrorCode::other;
    std::string message, path;
};

template <class F>
Failure failure_of(F f) {
    Failure r;
    try {
        f();
    } catch (const srm::Error &e) {
        r.thrown = true;
        r.code = e.code;
        r.message = e.what();
        r.path = e.path;
    }
    return r;
}

bool contains(const std::string &s, const std::string &part) { return s.find(part) != std::string::npos; }

// load_mesh(path) fails with `code`, a message naming the file and
// containing `part`, and the path in Error::path.
#define EXPECT_LOAD_FAILS(p, code_, part)                                                                       \
    do {                                                                                                       \
        const std::string p_ = (p);                                                                            \
        const Failure f_ = failure_of([&] { srm::load_mesh(p_); });                                            \
        EXPECT(f_.thrown);                                                                                     \
        if (f_.code != (code_))                                                                                \
            note(__LINE__, "%s: code %s, expected %s (%s)", p_.c_str(), srm::error_code_name(f_.code),         \
                 srm::error_code_name(code_), f_.message.c_str());                                             \
        if (!contains(f_.message, p_) || !contains(f_.message, part))                                          \
            note(__LINE__, "message '%s' lacks the path or '%s'", f_.message.c_str(), std::string(part).c_str()); \
        EXPECT(f_.path == p_);                                                                                 \
    } while (0)

// Vertex v of m is (x, y, z) exactly.
bool at(const srm::Mesh &m, size_t v, float x, float y, float z) {
    return v < m.num_vertices() && m.positions[3 * v] == x && m.positions[3 * v + 1] == y && m.positions[3 * v + 2] == z;
}

// z of the normal of face f (for faces in the z = 0 plane: its turn).
double turn(const srm::Mesh &m, size_t f) {
    const float *a = &m.positions[3 * m.indices[3 * f]], *b = &m.positions[3 * m.indices[3 * f + 1]],
                *c = &m.positions[3 * m.indices[3 * f + 2]];
    return double(b[0] - a[0]) * (c[1] - a[1]) - double(b[1] - a[1]) * (c[0] - a[0]);
}

bool face_is(const srm::Mesh &m, size_t f, uint32_t a, uint32_t b, uint32_t c) {
    return f < m.num_faces() && m.indices[3 * f] == a && m.indices[3 * f + 1] == b && m.indices[3 * f + 2] == c;
}

// ---- PLY ----------------------------------------------------------------------------

// The unit square as 4 vertices and two triangles (0 1 2) (0 2 3); vertex
// 2 is (1.5, 2.25, -0.5) so that coordinates are told apart.
const double kSquare[4][3] = {{0, 0, 0}, {1, 0, 0}, {1.5, 2.25, -0.5}, {0, 1, 0}};

struct PlyType {
    const char *name;
    int size;
    bool floating, is_signed;
};
const PlyType kTypes[] = {{"char", 1, false, true},    {"uchar", 1, false, false}, {"short", 2, false, true},
                          {"ushort", 2, false, false}, {"int", 4, false, true},    {"uint", 4, false, false},
                          {"float", 4, true, true},    {"double", 8, true, true},  {"int32", 4, false, true},
                          {"uint8", 1, false, false},  {"float32", 4, true, true}, {"float64", 8, true, true}};

void put(std::string &out, const PlyType &t, double v, bool big) {
    uint8_t b[8];
    if (t.floating && t.size == 4) {
        const float f = float(v);
        std::memcpy(b, &f, 4);
    } else if (t.floating) {
        std::memcpy(b, &v, 8);
    } else {
        const int64_t i = int64_t(v);
        std::memcpy(b, &i, 8);  // little-endian host: the low bytes first
    }
    for (int k = 0; k < t.size; ++k) out += char(b[big ? t.size - 1 - k : k]);
}

// A binary PLY of the square: coordinates of type `coord`, face lists of
// `count`/`index` types, an extra vertex property and an extra element.
std::string square_ply(const char *format, const PlyType &coord, const PlyType &count, const PlyType &index,
                       const char *list_name = "vertex_indices") {
    const bool big = std::strcmp(format, "binary_big_endian") == 0;
    std::string s = std::string("ply\nformat ") + format + " 1.0\ncomment made by a test\nelement vertex 4\n";
    s += std::string("property ") + coord.name + " x\nproperty " + coord.name + " y\nproperty " + coord.name +
         " z\nproperty uchar red\nelement face 2\nproperty list " + count.name + " " + index.name + " " + list_name +
         "\nproperty float quality\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
    const PlyType u8 = {"uchar", 1, false, false}, f32 = {"float", 4, true, true}, i32 = {"int", 4, false, true};
    for (const auto &v : kSquare) {
        for (double c : v) put(s, coord, coord.floating ? c : std::floor(c), big);
        put(s, u8, 200, big);
    }
    const uint32_t faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const auto &f : faces) {
        put(s, count, 3, big);
        for (int k = 0; k < 3; ++k) put(s, index, f[k], big);
        put(s, f32, 0.5, big);
    }
    put(s, i32, 0, big);
    put(s, i32, 1, big);
    return s;
}

void ply_binary() {
    const PlyType f32 = kTypes[6], f64 = kTypes[7], u8 = kTypes[1], i32 = kTypes[4];
    int n = 0;
    for (const char *format : {"binary_little_endian", "binary_big_endian"}) {
        // Every coordinate type.
        for (const PlyType &coord : kTypes) {
            const std::string p = write("coord" + std::to_string(n++) + ".ply", square_ply(format, coord, u8, i32));
            const srm::Mesh m = srm::load_mesh(p);
            EXPECT(m.num_vertices() == 4 && m.num_faces() == 2);
            // Integers: (1, 2, -1), the -1 of an unsigned type read as its largest value.
            const float low = coord.is_signed ? -1.0f : float(std::ldexp(1.0, 8 * coord.size) - 1);
            if (coord.floating) EXPECT(at(m, 2, 1.5f, 2.25f, -0.5f));
            else if (!at(m, 2, 1, 2, low)) note(__LINE__, "%s coordinates read wrong", coord.name);
            EXPECT(at(m, 1, 1, 0, 0));
            EXPECT(face_is(m, 0, 0, 1, 2) && face_is(m, 1, 0, 2, 3));
        }
        // Every list count and index type, with double coordinates.
        for (const PlyType &count : kTypes) {
            if (count.floating) continue;
            for (const PlyType &index : kTypes) {
                const std::string p = write("list" + std::to_string(n++) + ".ply", square_ply(format, f64, count, index));
                const srm::Mesh m = srm::load_mesh(p);
                EXPECT(m.num_faces() == 2 && face_is(m, 1, 0, 2, 3));
                EXPECT(at(m, 2, 1.5f, 2.25f, -0.5f));
            }
        }
        // `vertex_index`, as some writers name the list.
        const srm::Mesh m = srm::load_mesh(write("vi" + std::to_string(n++) + ".ply", square_ply(format, f32, u8, i32, "vertex_index")));
        EXPECT(m.num_faces() == 2 && face_is(m, 0, 0, 1, 2));
    }
    // A double that a float cannot hold exactly comes out as the nearest float.
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
                    "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    for (double v : {0.1, 1e-300, 123456.789, 1.0, 0.0, 2.0, 0.0, 1.0, 3.0}) put(s, f64, v, false);
    put(s, u8, 3, false);
    for (int i = 0; i < 3; ++i) put(s, i32, i, false);
    const srm::Mesh d = srm::load_mesh(write("precise.ply", s));
    EXPECT(at(d, 0, 0.1f, float(1e-300), 123456.789f));
}

void ply_ascii() {
    // Quads and a pentagon become fans; extra properties, a face property
    // and an extra element are read past; comments and CRLF lines are fine.
    const std::string p = write("ascii.ply",
                                "ply\r\nformat ascii 1.0\r\ncomment scanner output\r\nobj_info x\r\nelement vertex 5\r\n"
                                "property double x\r\nproperty double y\r\nproperty double z\r\nproperty float confidence\r\n"
                                "element face 2\r\nproperty list uchar int vertex_indices\r\nproperty uchar red\r\n"
                                "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
                                "0 0 0 0.5\r\n1 0 0 0.5\r\n1 1 0 0.5\r\n0 1 0 0.5\r\n-2.5e-1 3.0 1e2 0.5\r\n"
                                "4 0 1 2 3 255\r\n3 3 2 4 255\r\n0 1\r\n");
    const srm::Mesh m = srm::load_mesh(p);
    EXPECT(m.num_vertices() == 5 && m.num_faces() == 3);
    EXPECT(face_is(m, 0, 0, 1, 2) && face_is(m, 1, 0, 2, 3) && face_is(m, 2, 3, 2, 4));
    EXPECT(at(m, 4, -0.25f, 3.0f, 100.0f));
}

void ply_strips() {
    // Vertices on a 2 x 3 grid, y up: 0 1 2 along the bottom, 3 4 5 above.
    // Strip 0 3 1 4 2 5 gives four triangles, every other turned so that all
    // face +z; after -1 a second strip 3 4 0 starts afresh; 1 1 4 is a
    // joining triangle with a repeated vertex, dropped.
    const char *head = "ply\nformat %s 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
                       "element tristrips 1\nproperty list %s %s vertex_indices\nend_header\n";
    const int strip[] = {0, 3, 1, 4, 2, 5, -1, 4, 3, 1, 1, 4};
    const float grid[6][3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    for (int variant = 0; variant < 3; ++variant) {
        char h[512];
        const char *format = variant == 0 ? "ascii" : variant == 1 ? "binary_little_endian" : "binary_big_endian";
        std::snprintf(h, sizeof h, head, format, variant == 2 ? "uint" : "int", variant == 2 ? "short" : "int");
        std::string s = h;
        const PlyType f32 = kTypes[6], i32 = kTypes[4], u32 = kTypes[5], i16 = kTypes[2];
        if (variant == 0) {
            for (const auto &v : grid) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " 0\n";
            s += "12";
            for (int i : strip) s += " " + std::to_string(i);
            s += "\n";
        } else {
            const bool big = variant == 2;
            for (const auto &v : grid)
                for (float c : v) put(s, f32, c, big);
            put(s, big ? u32 : i32, 12, big);
            for (int i : strip) put(s, big ? i16 : i32, i, big);
        }
        const srm::Mesh m = srm::load_mesh(write("strips" + std::to_string(variant) + ".ply", s));
        EXPECT(m.num_vertices() == 6);
        // (0 3 1) (1 3 4) (1 4 2) (2 4 5), then (4 3 1), (1 3 1) dropped, (1 1 4) dropped.
        if (m.num_faces() != 5) note(__LINE__, "%s strips: %zu faces, expected 5", format, m.num_faces());
        EXPECT(face_is(m, 0, 0, 3, 1) && face_is(m, 1, 1, 3, 4) && face_is(m, 2, 1, 4, 2) && face_is(m, 3, 2, 4, 5));
        EXPECT(face_is(m, 4, 4, 3, 1));
        for (size_t f = 0; f < 4 && f < m.num_faces(); ++f)
            if (!(turn(m, f) < 0)) note(__LINE__, "%s strips: face %zu turns the other way", format, f);
    }
}

void ply_errors() {
    const PlyType u8 = kTypes[1], i32 = kTypes[4], f32 = kTypes[6];
    const std::string good = square_ply("binary_little_endian", f32, u8, i32);
    // Cut short anywhere in the body: an error, never garbage.
    const size_t body = good.find("end_header\n") + 11;
    for (size_t cut = body; cut < good.size(); cut += 7)
        EXPECT_LOAD_FAILS(write("cut.ply", good.substr(0, cut)), srm::ErrorCode::malformed_file, "ends early");
    EXPECT_LOAD_FAILS(write("cut-header.ply", good.substr(0, 60)), srm::ErrorCode::malformed_file, "end_header");
    EXPECT_LOAD_FAILS(write("notply.ply", "solid x\n"), srm::ErrorCode::malformed_file, "not a PLY file");
    EXPECT_LOAD_FAILS(write("empty.ply", ""), srm::ErrorCode::empty_mesh, "empty");
    std::string oor = good;
    oor[body + 4 * (3 * 4 + 1) + 1] = 9;  // past 4 vertices of x y z red and a count: index 9 of 4
    EXPECT_LOAD_FAILS(write("oor.ply", oor), srm::ErrorCode::malformed_file, "out of range");
    EXPECT_LOAD_FAILS(write("points.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                          "property float z\nend_header\n0 0 0\n"),
                      srm::ErrorCode::empty_mesh, "no face");
    EXPECT_LOAD_FAILS(write("word.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                        "end_header\n0 0 0\n1 0 zero\n"),
                      srm::ErrorCode::malformed_file, "'zero' is not a number");
    EXPECT_LOAD_FAILS(write("type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty real x\nend_header\n"),
                      srm::ErrorCode::malformed_file, "unknown type 'real'");
    EXPECT_LOAD_FAILS(write("noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                                       "element face 0\nproperty list uchar int vertex_indices\nend_header\n0 0\n"),
                      srm::ErrorCode::malformed_file, "x, y or z");
    // Doubles no float holds, and not-a-number.
    for (const char *v : {"1e300", "-1e39", "nan"})
        EXPECT_LOAD_FAILS(write("big.ply", std::string("ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n"
                                                       "property double y\nproperty double z\nelement face 1\n"
                                                       "property list uchar int vertex_indices\nend_header\n0 0 ") +
                                               v + "\n1 0 0\n0 1 0\n3 0 1 2\n"),
                          srm::ErrorCode::malformed_file, "no float");
    // An element without properties holds nothing to read, whatever its count.
    const srm::Mesh hollow = srm::load_mesh(write("hollow.ply", "ply\nformat ascii 1.0\nelement material 18446744073709551615\n"
                                                                "element vertex 3\nproperty float x\nproperty float y\n"
                                                                "property float z\nelement face 1\n"
                                                                "property list uchar int vertex_indices\nend_header\n"
                                                                "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    EXPECT(hollow.num_faces() == 1 && at(hollow, 1, 1, 0, 0));
    // A count far beyond the file: refused, not allocated.
    EXPECT_LOAD_FAILS(write("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                                        "property float y\nproperty float z\nelement face 1\n"
                                        "property list uchar int vertex_indices\nend_header\n\1\2\3"),
                      srm::ErrorCode::malformed_file, "ends early");
}

// ---- OBJ -------------------------------------------------------------------------------

void obj_files() {
    // A pentagon, tabs and CRLF, a continued line, v with w and with colours.
    const srm::Mesh a = srm::load_mesh(write("ngon.obj", "# pentagon\r\nv\t0 0 0\r\nv 1 0 0 1\r\nv 2 1 0 0.5 0.5 0.5\r\n"
                                                          "v  1 2 0\r\nv 0 1.5 -3.25\r\nf 1 2 3 \\\r\n 4 5\r\n"));
    EXPECT(a.num_vertices() == 5 && a.num_faces() == 3);
    EXPECT(face_is(a, 0, 0, 1, 2) && face_is(a, 1, 0, 2, 3) && face_is(a, 2, 0, 3, 4));
    EXPECT(at(a, 4, 0, 1.5f, -3.25f) && at(a, 0, 0, 0, 0));
    // Negative indices count back from the last vertex read so far.
    const srm::Mesh b = srm::load_mesh(write("negative.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 0 1 0\n"
                                                              "f -4/-1 -2/-1 -1/-1\nvt 0 0\nf -1//1 -4//1 -3//1\n"));
    EXPECT(b.num_vertices() == 4 && b.num_faces() == 3);
    EXPECT(face_is(b, 0, 0, 1, 2) && face_is(b, 1, 0, 2, 3) && face_is(b, 2, 3, 0, 1));
    // Objects, groups, materials, smoothing, lines and points: one mesh.
    const srm::Mesh c = srm::load_mesh(write("objects.obj", "mtllib missing.mtl\no first\ng g1\nv 0 0 0\nv 1 0 0\nv 1 1 0\n"
                                                             "vt 0 0\nvn 0 0 1\nusemtl red\ns 1\nf 1/1/1 2/1/1 3/1/1\n"
                                                             "o second\ng g2 g3\nv 5 0 0\nv 6 0 0\nv 6 1 0\nl 4 5\np 6\n"
                                                             "f 4/1 5/1 6/1\ng\nf 4//1 6//1 5//1\n"));
    EXPECT(c.num_vertices() == 6 && c.num_faces() == 3);
    EXPECT(face_is(c, 1, 3, 4, 5) && face_is(c, 2, 3, 5, 4) && at(c, 3, 5, 0, 0));

    EXPECT_LOAD_FAILS(write("noface.obj", "v 0 0 0\nv 1 0 0\n"), srm::ErrorCode::empty_mesh, "no triangles");
    EXPECT_LOAD_FAILS(write("badv.obj", "v 0 0 0\nv 1 zero 0\n"), srm::ErrorCode::malformed_file, "line 2");
    EXPECT_LOAD_FAILS(write("badf.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 x\n"), srm::ErrorCode::malformed_file, "line 4");
    EXPECT_LOAD_FAILS(write("zero.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 0 1 2\n"), srm::ErrorCode::malformed_file, "'0'");
    EXPECT_LOAD_FAILS(write("back.obj", "v 0 0 0\nv 1 0 0\nf 1 2 -3\n"), srm::ErrorCode::malformed_file, "out of range");
    EXPECT_LOAD_FAILS(write("oor.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n"), srm::ErrorCode::malformed_file, "out of range");
    EXPECT_LOAD_FAILS(write("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n"), srm::ErrorCode::malformed_file, "fewer than 3");
}

// What a function writes to stdout and stderr (fds 1 and 2), captured in a
// file while it runs.
template <class F>
std::string output_of(F f) {
    std::fflush(stdout);
    std::fflush(stderr);
    const std::string p = path_of("captured.txt");
    const int fd = open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int saved1 = dup(1), saved2 = dup(2);
    dup2(fd, 1);
    dup2(fd, 2);
    close(fd);
    try {
        f();
    } catch (...) {
    }
    std::fflush(stdout);
    std::fflush(stderr);
    dup2(saved1, 1);
    dup2(saved2, 2);
    close(saved1);
    close(saved2);
    std::string out;
    if (std::FILE *in = std::fopen(p.c_str(), "rb")) {
        char buf[512];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) out.append(buf, n);
        std::fclose(in);
    }
    return out;
}

void quiet_empty_files() {
    // An empty file of each format: one error in our words, nothing printed.
    for (const char *ext : {"obj", "ply", "stl", "off", "glb", "gltf", "m", "js"}) {
        const std::string p = write(std::string("empty.") + ext, "");
        Failure f;
        const std::string printed = output_of([&] { f = failure_of([&] { srm::load_mesh(p); }); });
        if (!printed.empty()) note(__LINE__, "reading an empty .%s printed '%s'", ext, printed.c_str());
        EXPECT(f.thrown && contains(f.message, p));
        if (f.code != srm::ErrorCode::empty_mesh) note(__LINE__, ".%s: %s", ext, f.message.c_str());
        EXPECT(contains(f.message, "empty"));
    }
    // A binary file under .obj: no triangles, and silence too.
    std::string junk;
    for (int i = 0; i < 1024; ++i) junk += char(i * 37);
    const std::string p = write("junk.obj", junk);
    const std::string printed = output_of([&] { srm::load_mesh(p); });
    EXPECT(printed.empty());
}

// ---- STL and OFF -------------------------------------------------------------------------

void stl_files() {
    const std::string ascii = "solid square\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n"
                              "      vertex 1 0 0\n      vertex 1.5 2.25 -0.5\n    endloop\n  endfacet\n"
                              "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1.5 2.25 -0.5\n"
                              "      vertex 0 1 0\n    endloop\n  endfacet\nendsolid square\n";
    const srm::Mesh a = srm::load_mesh(write("ascii.stl", ascii));
    EXPECT(a.num_vertices() == 4 && a.num_faces() == 2);  // shared corners merged
    EXPECT(face_is(a, 0, 0, 1, 2) && face_is(a, 1, 0, 2, 3) && at(a, 2, 1.5f, 2.25f, -0.5f));

    const int faces[2][3] = {{0, 1, 2}, {0, 2, 3}};
    for (const char *header : {"binary from a test", "solid but binary"}) {
        std::string b(80, '\0');
        std::memcpy(&b[0], header, std::strlen(header));
        const uint32_t n = 2;
        b.append(reinterpret_cast<const char *>(&n), 4);
        for (const auto &f : faces) {
            const float normal[3] = {0, 0, 1};
            b.append(reinterpret_cast<const char *>(normal), 12);
            for (int k = 0; k < 3; ++k) {
                const float v[3] = {float(kSquare[f[k]][0]), float(kSquare[f[k]][1]), float(kSquare[f[k]][2])};
                b.append(reinterpret_cast<const char *>(v), 12);
            }
            b.append(2, '\0');
        }
        const srm::Mesh m = srm::load_mesh(write("binary.stl", b));
        EXPECT(m.num_vertices() == 4 && m.num_faces() == 2);
        EXPECT(face_is(m, 1, 0, 2, 3) && at(m, 2, 1.5f, 2.25f, -0.5f));
        EXPECT_LOAD_FAILS(write("short.stl", b.substr(0, b.size() - 10)), srm::ErrorCode::malformed_file,
                          header[0] == 's' ? "do not fit" : "not a binary STL");
    }
    EXPECT_LOAD_FAILS(write("facet.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n"),
                      srm::ErrorCode::malformed_file, "three numbers");
}

void off_files() {
    // COFF: RGBA per vertex; face colours; comments and blank lines.
    const srm::Mesh a = srm::load_mesh(write("colour.off", "COFF\n# a square\n4 2 0\n\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                                           "1.5 2.25 -0.5 0 0 255 255\n0 1 0 9 9 9 255\n"
                                                           "3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5 1\n"));
    EXPECT(a.num_vertices() == 4 && a.num_faces() == 2);
    EXPECT(face_is(a, 1, 0, 2, 3) && at(a, 2, 1.5f, 2.25f, -0.5f) && at(a, 3, 0, 1, 0));
    // Plain OFF with the counts on the first line and values across lines.
    const srm::Mesh b = srm::load_mesh(write("plain.off", "OFF 4 1 0\n0 0 0 1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"));
    EXPECT(b.num_vertices() == 4 && b.num_faces() == 2 && face_is(b, 1, 0, 2, 3) && at(b, 2, 1, 1, 0));
    // NOFF and CNOFF: normals (and colours) after x y z.
    const srm::Mesh c = srm::load_mesh(write("normals.off", "CNOFF\n3 1 0\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n"
                                                            "0 2 0 0 0 1 1 1 1\n3 0 1 2\n"));
    EXPECT(c.num_faces() == 1 && at(c, 2, 0, 2, 0));
    EXPECT_LOAD_FAILS(write("4d.off", "4OFF\n3 1 0\n0 0 0 0\n1 0 0 0\n0 1 0 0\n3 0 1 2\n"),
                      srm::ErrorCode::unsupported_format, "4OFF");
    EXPECT_LOAD_FAILS(write("cut.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n"), srm::ErrorCode::malformed_file,
                      "ends before");
    EXPECT_LOAD_FAILS(write("counts.off", "OFF\n3000000 1 0\n0 0 0\n"), srm::ErrorCode::malformed_file, "do not fit");
}

// ---- glTF --------------------------------------------------------------------------------

std::string base64(const std::string &in) {
    static const char k[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(uint8_t(in[i])) << 16;
        if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
        if (i + 2 < in.size()) v |= uint8_t(in[i + 2]);
        out += k[v >> 18];
        out += k[(v >> 12) & 63];
        out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? k[v & 63] : '=';
    }
    return out;
}

template <class T>
std::string bytes_of(const std::vector<T> &v) {
    return std::string(reinterpret_cast<const char *>(v.data()), v.size() * sizeof(T));
}

void gltf_scenes() {
    // One triangle (0,0,0) (1,0,0) (0,1,0); mesh 0 draws it twice (indexed,
    // then not), mesh 1 once. Node 0 (mesh 0) moves by +10 x and has child
    // node 1 (mesh 1) scaled by 2; node 2 (mesh 1) has a matrix moving +5 z;
    // node 3, outside the scene, is not drawn.
    const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::vector<uint16_t> idx = {0, 1, 2, 0};
    const std::string buffer = bytes_of(pos) + bytes_of(idx);
    const std::string json =
        "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" + std::to_string(buffer.size()) +
        ",\"uri\":\"data:application/octet-stream;base64," + base64(buffer) +
        "\"}],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},"
        "{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],"
        "\"max\":[1,1,0]},{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1},{\"attributes\":{\"POSITION\":0}},"
        "{\"attributes\":{\"POSITION\":0},\"mode\":1}]},"
        "{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":4}]}],"
        "\"nodes\":[{\"mesh\":0,\"translation\":[10,0,0],\"children\":[1]},{\"mesh\":1,\"scale\":[2,2,2]},"
        "{\"mesh\":1,\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,5,1]},{\"mesh\":0}],"
        "\"scenes\":[{\"nodes\":[0,2]}],\"scene\":0}";
    const srm::Mesh m = srm::load_mesh(write("scene.gltf", json));
    EXPECT(m.num_vertices() == 12 && m.num_faces() == 4);  // the lines primitive is left out
    EXPECT(at(m, 0, 10, 0, 0) && at(m, 4, 11, 0, 0));       // node 0, both primitives
    EXPECT(at(m, 7, 12, 0, 0) && at(m, 8, 10, 2, 0));       // node 1: scaled, then moved with its parent
    EXPECT(at(m, 9, 0, 0, 5) && at(m, 11, 0, 1, 5));        // node 2: its matrix
    EXPECT(face_is(m, 3, 9, 10, 11));

    EXPECT_LOAD_FAILS(write("broken.gltf", json.substr(0, json.size() / 2)), srm::ErrorCode::malformed_file, "glTF");
    std::string bad = json;
    bad.replace(bad.find("\"count\":3,\"type\":\"SCALAR\""), 25, "\"count\":9,\"type\":\"SCALAR\"");
    EXPECT_LOAD_FAILS(write("past.gltf", bad), srm::ErrorCode::malformed_file, "");
}

void gltf_draco() {
    // A Draco-compressed primitive (KHR_draco_mesh_compression), coded here
    // with libdraco, under a node that moves it by +3 z.
    const srm::Mesh torus = srm::make_torus(12, 6, 1.0f, 0.25f);
    srm::DracoOptions o;
    o.method = srm::DracoOptions::Method::sequential;
    o.prediction = srm::DracoOptions::Prediction::difference;
    const std::vector<uint8_t> stream = srm::encode_draco(torus, o);
    const std::string buffer = bytes_of(stream);
    const std::string json =
        "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
        "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],\"buffers\":[{\"byteLength\":" +
        std::to_string(buffer.size()) + ",\"uri\":\"data:application/octet-stream;base64," + base64(buffer) +
        "\"}],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":" + std::to_string(buffer.size()) +
        "}],\"accessors\":[{\"componentType\":5126,\"count\":" + std::to_string(torus.num_vertices()) +
        ",\"type\":\"VEC3\",\"min\":[-1.25,-1.25,-0.25],\"max\":[1.25,1.25,0.25]},{\"componentType\":5125,\"count\":" +
        std::to_string(torus.indices.size()) +
        ",\"type\":\"SCALAR\"}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,"
        "\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":0,\"attributes\":{\"POSITION\":0}}}}]}],"
        "\"nodes\":[{\"mesh\":0,\"translation\":[0,0,3]}],\"scenes\":[{\"nodes\":[0]}],\"scene\":0}";
    const srm::Mesh m = srm::load_mesh(write("draco.gltf", json));
    EXPECT(m.num_faces() == torus.num_faces());
    EXPECT(m.num_vertices() == torus.num_vertices());
    // Every input vertex, moved, within the 14-bit quantization of a corner.
    double worst = 0;
    for (size_t i = 0; i < torus.num_vertices(); ++i) {
        double best = 1e9;
        for (size_t j = 0; j < m.num_vertices(); ++j) {
            double d = 0;
            for (int c = 0; c < 3; ++c)
                d = std::max(d, std::abs(double(torus.positions[3 * i + c]) + (c == 2 ? 3 : 0) - m.positions[3 * j + c]));
            best = std::min(best, d);
        }
        worst = std::max(worst, best);
    }
    if (!(worst < 1e-3)) note(__LINE__, "Draco primitive: a vertex is %g away", worst);
}

// ---- damaged files -----------------------------------------------------------------------

// Files of every text and binary reader with bytes changed, cut or
// repeated (a fixed pseudo-random sequence): each reads to a mesh whose
// indices are in range, or fails with srm::Error naming the file; no
// other exception, no crash (the sanitize build watches the reads).
void damaged_files() {
    const PlyType u8 = kTypes[1], i32 = kTypes[4], f64 = kTypes[7];
    const struct {
        const char *name;
        std::string bytes;
    } seeds[] = {
        {"d.ply", square_ply("binary_little_endian", f64, u8, i32)},
        {"d.ply", square_ply("binary_big_endian", kTypes[6], kTypes[3], kTypes[2])},
        {"d.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
                  "5 0 1 2 -1 2\n"},
        {"d.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/1 3/1 4/1\nf -1 -2 -3\n"},
        {"d.off", "COFF\n4 2 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n1 1 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n3 0 2 3 1 0 0\n"},
        {"d.stl", "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n"
                  "endsolid s\n"},
        {"d.m", "Vertex 1 0 0 0\nVertex 2 1 0 0\nVertex 5 0 1 0 {normal=(0 0 1)}\nFace 1 1 2 5\n"},
        {"d.js", "exports.positions=[[0,0,0],[1,0,0],[0,1,0]];exports.cells=[[0,1,2]];"},
    };
    uint32_t state = 12345;
    auto next = [&state] {
        state = state * 1664525u + 1013904223u;
        return state >> 8;
    };
    const char kBytes[] = {'0', '9', '-', '.', ' ', '\n', '/', 'e', '\0', '\xff', '\x80', '#', '\\'};
    int errors = 0, meshes = 0;
    for (const auto &seed : seeds) {
        for (int trial = 0; trial < 300; ++trial) {
            std::string s = seed.bytes;
            for (int k = 1 + int(next() % 3); k > 0 && !s.empty(); --k) {
                const size_t at = next() % s.size();
                switch (next() % 4) {
                case 0: s[at] = kBytes[next() % sizeof kBytes]; break;
                case 1: s[at] = char(next()); break;
                case 2: s.erase(at, 1 + next() % 8); break;
                default: s.insert(at, s.substr(at, 1 + next() % 16)); break;
                }
            }
            const std::string p = write(seed.name, s);
            try {
                const srm::Mesh m = srm::load_mesh(p);
                ++meshes;
                for (uint32_t i : m.indices)
                    if (i >= m.num_vertices()) {
                        note(__LINE__, "%s, trial %d: index %u of %zu vertices", seed.name, trial, i, m.num_vertices());
                        break;
                    }
                if (m.num_faces() == 0) note(__LINE__, "%s, trial %d: a mesh without faces", seed.name, trial);
            } catch (const srm::Error &e) {
                ++errors;
                if (!contains(e.what(), p) || e.path != p) note(__LINE__, "%s: '%s'", seed.name, e.what());
            } catch (const std::exception &e) {
                note(__LINE__, "%s, trial %d: %s", seed.name, trial, e.what());
            }
        }
    }
    // Both outcomes happen: the damage is neither always harmless nor always fatal.
    EXPECT(errors > 100 && meshes > 100);
}

// ---- files, options, outputs ----------------------------------------------------------------

void file_errors() {
    EXPECT_LOAD_FAILS(path_of("missing.obj"), srm::ErrorCode::cannot_open, "No such file");
    mkdir(path_of("folder.ply").c_str(), 0755);
    EXPECT_LOAD_FAILS(path_of("folder.ply"), srm::ErrorCode::cannot_open, "directory");
    EXPECT_LOAD_FAILS(write("mesh.xyz", "1 2 3\n"), srm::ErrorCode::unsupported_format, "'.xyz'");
    EXPECT_LOAD_FAILS(write("noext", "1 2 3\n"), srm::ErrorCode::unsupported_format, "no file extension");
    // Extensions in any case.
    const srm::Mesh m = srm::load_mesh(write("UPPER.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    EXPECT(m.num_faces() == 1);
    EXPECT(std::string(srm::error_code_name(srm::ErrorCode::malformed_file)) == "malformed_file");
    // Callers that catch std::runtime_error or srm::Error as before still can.
    bool caught = false;
    try {
        srm::load_mesh(path_of("missing.obj"));
    } catch (const std::runtime_error &) {
        caught = true;
    }
    EXPECT(caught);
}

void outputs() {
    const std::string nodir = path_of("no-such-dir/x.srm");
    Failure f = failure_of([&] { srm::check_writable(nodir); });
    EXPECT(f.thrown && f.code == srm::ErrorCode::cannot_write && contains(f.message, nodir) && f.path == nodir);
    EXPECT(contains(f.message, "does not exist"));
    f = failure_of([&] { srm::check_writable(g_dir); });
    EXPECT(f.thrown && f.code == srm::ErrorCode::cannot_write && contains(f.message, "directory"));
    f = failure_of([&] { srm::check_writable(path_of("junk.obj/x.srm")); });  // under a file
    EXPECT(f.thrown && f.code == srm::ErrorCode::cannot_write);

    mkdir(path_of("out").c_str(), 0755);
    const std::string ok = path_of("out/a.srm");
    EXPECT(!failure_of([&] { srm::check_writable(ok); }).thrown);
    EXPECT(listing(path_of("out")).empty());  // the check leaves nothing behind
    srm::write_file(ok, std::vector<uint8_t>(1000, 7));
    EXPECT(srm::read_file(ok).size() == 1000);
    srm::write_file(ok, std::vector<uint8_t>(10, 8));  // replaced whole
    EXPECT(srm::read_file(ok) == std::vector<uint8_t>(10, 8));
    const std::vector<std::string> names = listing(path_of("out"));
    EXPECT(names.size() == 1 && names[0] == "a.srm");

    f = failure_of([&] { srm::write_file(nodir, {1, 2, 3}); });
    EXPECT(f.thrown && f.code == srm::ErrorCode::cannot_write && contains(f.message, nodir));
    f = failure_of([&] { srm::save_mesh(path_of("no-such-dir/x.obj"), srm::make_icosphere(0)); });
    EXPECT(f.thrown && f.code == srm::ErrorCode::cannot_write);
    f = failure_of([&] { srm::save_mesh(path_of("out/x.stl"), srm::make_icosphere(0)); });
    EXPECT(f.thrown && f.code == srm::ErrorCode::unsupported_format && !exists(path_of("out/x.stl")));
}

void options() {
    const srm::EncodeOptions good;
    EXPECT(!failure_of([&] { srm::check_options(good); }).thrown);
    auto refused = [](srm::EncodeOptions o, const char *part) {
        const Failure f = failure_of([&] { srm::check_options(o); });
        if (!f.thrown || f.code != srm::ErrorCode::bad_option || !contains(f.message, part))
            note(__LINE__, "options with a bad %s: '%s'", part, f.message.c_str());
    };
    srm::EncodeOptions o;
    o.grid_bits = 21;
    refused(o, "grid bits");
    o = good;
    o.levels = 9;
    refused(o, "levels");
    o = good;
    o.base_faces = -1;
    refused(o, "base faces");
    o = good;
    o.layer_ratio = 0.5;
    refused(o, "layer ratio");
    o = good;
    o.fit_target_db = std::nan("");
    refused(o, "fit target");
    o = good;
    o.reach_passes = -2;
    refused(o, "reach passes");
    // encode() refuses them at once, before any work on the mesh.
    o = good;
    o.dir_bits = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const Failure f = failure_of([&] { srm::encode(srm::make_bumpy_sphere(5, 0.15f), o, nullptr); });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT(f.thrown && f.code == srm::ErrorCode::bad_option && contains(f.message, "direction bits"));
    if (!(s < 2)) note(__LINE__, "encode() took %.1f s to refuse its options", s);
}

// The srmesh command beside this test binary (build/CONFIG/srmesh).
std::string cli_path() {
    char self[4096];
    const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return "";
    std::string p(self, size_t(n));
    p = p.substr(0, p.find_last_of('/'));  // .../tests
    return p.substr(0, p.find_last_of('/')) + "/srmesh";
}

std::string text_file(const std::string &p) {
    std::string s;
    if (std::FILE *f = std::fopen(p.c_str(), "rb")) {
        char buf[512];
        size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
        std::fclose(f);
    }
    return s;
}

void cli_fails_fast() {
    const std::string cli = cli_path();
    if (!exists(cli)) {
        note(__LINE__, "%s not built", cli.c_str());
        return;
    }
    const std::string err = path_of("cli-stderr.txt"), out = path_of("cli-out");
    mkdir(out.c_str(), 0755);
    // A mesh whose encode takes seconds: the unwritable output must be
    // reported before any of that work, and nothing left behind.
    const std::string target = out + "/missing/x.srm";
    struct Case {
        std::string args, names;
    } cases[] = {
        {"encode --generate bumpy --quiet -o " + target, target},
        {"encode " + path_of("ascii.ply") + " -o " + target, target},
        {"encode --generate bumpy -o " + out, out},
        {"encode " + path_of("missing.ply") + " -o " + out + "/y.srm", path_of("missing.ply")},
        {"encode " + path_of("empty.obj") + " -o " + out + "/y.srm", path_of("empty.obj")},
        {"encode --generate bumpy --grid-bits 30 -o " + out + "/y.srm", "--grid-bits"},
        {"decode " + path_of("missing.srm") + " -o " + out + "/missing/x.obj", out + "/missing/x.obj"},
        {"render --generate torus -o " + out + "/missing/x.png", out + "/missing/x.png"},
        {"draco --generate torus -o " + out + "/missing/x.drc", out + "/missing/x.drc"},
    };
    for (const Case &c : cases) {
        const auto t0 = std::chrono::steady_clock::now();
        const int rc = std::system((cli + " " + c.args + " >/dev/null 2>" + err).c_str());
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string msg = text_file(err);
        if (rc == 0) note(__LINE__, "srmesh %s succeeded", c.args.c_str());
        if (!(s < 2)) note(__LINE__, "srmesh %s took %.1f s to fail", c.args.c_str(), s);
        if (!contains(msg, c.names)) note(__LINE__, "srmesh %s said '%s'", c.args.c_str(), msg.c_str());
        // One line of our own, no library's log line.
        if (std::count(msg.begin(), msg.end(), '\n') != 1 || msg.compare(0, 7, "srmesh ") != 0)
            note(__LINE__, "srmesh %s printed '%s'", c.args.c_str(), msg.c_str());
    }
    EXPECT(listing(out).empty());
    // A mesh too small to encode is found out late: still nothing is left.
    EXPECT(std::system((cli + " encode " + path_of("colour.off") + " -o " + out + "/z.srm --quiet >/dev/null 2>" + err).c_str()) != 0);
    EXPECT(listing(out).empty());
    // And a good run leaves exactly its output.
    EXPECT(std::system((cli + " encode --generate icosphere --levels 2 -o " + out + "/z.srm --quiet >/dev/null 2>" + err).c_str()) == 0);
    const std::vector<std::string> left = listing(out);
    EXPECT(left.size() == 1 && left[0] == "z.srm");
}

void test_ply_binary(void **) { run(ply_binary); }
void test_ply_ascii(void **) { run(ply_ascii); }
void test_ply_strips(void **) { run(ply_strips); }
void test_ply_errors(void **) { run(ply_errors); }
void test_obj(void **) { run(obj_files); }
void test_quiet_empty_files(void **) { run(quiet_empty_files); }
void test_stl(void **) { run(stl_files); }
void test_off(void **) { run(off_files); }
void test_gltf_scenes(void **) { run(gltf_scenes); }
void test_gltf_draco(void **) { run(gltf_draco); }
void test_damaged_files(void **) { run(damaged_files); }
void test_file_errors(void **) { run(file_errors); }
void test_outputs(void **) { run(outputs); }
void test_options(void **) { run(options); }
void test_cli_fails_fast(void **) { run(cli_fails_fast); }

}  // namespace

int main(int argc, char **argv) {
    char dir[] = "/tmp/srmesh-inputs-XXXXXX";
    if (!mkdtemp(dir)) return 1;
    g_dir = dir;
    if (argc > 1) cmocka_set_test_filter(argv[1]);  // e.g. "test_ply*"
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_ply_binary),   cmocka_unit_test(test_ply_ascii),    cmocka_unit_test(test_ply_strips),
        cmocka_unit_test(test_ply_errors),   cmocka_unit_test(test_obj),          cmocka_unit_test(test_quiet_empty_files),
        cmocka_unit_test(test_stl),          cmocka_unit_test(test_off),          cmocka_unit_test(test_gltf_scenes),
        cmocka_unit_test(test_gltf_draco),   cmocka_unit_test(test_damaged_files), cmocka_unit_test(test_file_errors),  cmocka_unit_test(test_outputs),
        cmocka_unit_test(test_options),      cmocka_unit_test(test_cli_fails_fast),
    };
    const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
    std::system(("rm -rf '" + g_dir + "'").c_str());
    return failed;
}
