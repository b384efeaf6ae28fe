// ply_io.cpp - reading PLY: ASCII and binary of either byte order.
//
// Positions are the x, y, z properties of the `vertex` element, of any
// scalar type; faces are the `face` element's `vertex_indices` (or
// `vertex_index`) lists, or the `tristrips` element's `vertex_indices`
// strips (split at -1, every other triangle turned to keep the
// orientation). Every other property and element is read past. The header
// says how long a binary file must be; a file that ends early, or whose
// values do not parse, is refused with the element and item where it broke.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "mesh_internal.hpp"

namespace srm {
namespace {

enum class Type { none, i8, u8, i16, u16, i32, u32, f32, f64 };

Type type_of(const std::string &s) {
    static const struct {
        const char *a, *b;
        Type t;
    } names[] = {{"char", "int8", Type::i8},     {"uchar", "uint8", Type::u8},     {"short", "int16", Type::i16},
                 {"ushort", "uint16", Type::u16}, {"int", "int32", Type::i32},     {"uint", "uint32", Type::u32},
                 {"float", "float32", Type::f32}, {"double", "float64", Type::f64}};
    for (const auto &n : names)
        if (s == n.a || s == n.b) return n.t;
    return Type::none;
}

size_t size_of(Type t) {
    switch (t) {
    case Type::i8: case Type::u8: return 1;
    case Type::i16: case Type::u16: return 2;
    case Type::i32: case Type::u32: case Type::f32: return 4;
    case Type::f64: return 8;
    default: return 0;
    }
}

struct Property {
    std::string name;
    Type type = Type::none;   // of the value, or of a list's items
    Type count = Type::none;  // of a list's length; none for a scalar
};

struct Element {
    std::string name;
    size_t count = 0;
    std::vector<Property> props;
};

enum class Format { ascii, little, big };

// Values one after another from the body, as doubles (every PLY type fits).
struct Body {
    const std::string &path;
    const uint8_t *p, *end;
    Format format;
    const char *element = "";
    size_t item = 0;

    [[noreturn]] void fail(const std::string &what) const {
        file_error(ErrorCode::malformed_file, path,
                   "PLY: " + what + " in element '" + element + "', item " + std::to_string(item + 1));
    }

    double next(Type t) {
        if (format == Format::ascii) return next_word();
        const size_t n = size_of(t);
        if (size_t(end - p) < n) fail("the file ends early");
        uint8_t b[8];
        for (size_t i = 0; i < n; ++i) b[i] = p[format == Format::big ? n - 1 - i : i];
        p += n;
        // The host is little-endian (as save_ply assumes).
        switch (t) {
        case Type::i8: return static_cast<int8_t>(b[0]);
        case Type::u8: return b[0];
        case Type::i16: { int16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::u16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
        case Type::i32: { int32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::u32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
        case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
        default: { double v; std::memcpy(&v, b, 8); return v; }
        }
    }

    double next_word() {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) ++p;
        if (p == end) fail("the file ends early");
        char word[64];
        size_t n = 0;
        while (p < end && !(*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) {
            if (n + 1 == sizeof word) fail("a value is too long");
            word[n++] = static_cast<char>(*p++);
        }
        word[n] = 0;
        char *stop = nullptr;
        const double v = std::strtod(word, &stop);
        if (*stop) fail("'" + std::string(word) + "' is not a number");
        return v;
    }

    // A list's length, checked against what the rest of the file can hold.
    size_t length(Type t) {
        const double v = next(t);
        if (!(v >= 0 && v <= 4294967295.0 && v == std::floor(v))) fail("a list length is not a count");
        const size_t n = static_cast<size_t>(v);
        if (n > size_t(end - p)) fail("the file ends early (a list is longer than the rest of the file)");
        return n;
    }
};

std::vector<std::string> words_of(const std::string &line) {
    std::vector<std::string> w;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        const size_t start = i;
        while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
        if (i > start) w.push_back(line.substr(start, i - start));
    }
    return w;
}

}  // namespace

Mesh load_ply(const std::string &path) {
    const std::vector<uint8_t> bytes = read_file(path);
    auto bad = [&](const std::string &what) { file_error(ErrorCode::malformed_file, path, "PLY: " + what); };
    if (bytes.empty()) file_error(ErrorCode::empty_mesh, path, "the file is empty");
    if (bytes.size() < 4 || std::memcmp(bytes.data(), "ply", 3) != 0 || (bytes[3] != '\n' && bytes[3] != '\r'))
        bad("not a PLY file (it does not begin with 'ply')");

    // The header: lines up to end_header.
    Format format = Format::ascii;
    bool have_format = false;
    std::vector<Element> elements;
    size_t at = 0;
    for (int line_no = 1;; ++line_no) {
        if (at >= bytes.size()) bad("the header has no end_header line");
        size_t eol = at;
        while (eol < bytes.size() && bytes[eol] != '\n') ++eol;
        if (eol == bytes.size()) bad("the header has no end_header line");
        const std::string line(bytes.begin() + long(at), bytes.begin() + long(eol));
        at = eol + 1;
        const std::vector<std::string> w = words_of(line);
        const std::string where = "header line " + std::to_string(line_no) + ": ";
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || (line_no == 1 && w[0] == "ply")) continue;
        if (w[0] == "end_header") break;
        if (w[0] == "format") {
            if (w.size() < 2) bad(where + "format without a name");
            if (w[1] == "ascii") format = Format::ascii;
            else if (w[1] == "binary_little_endian") format = Format::little;
            else if (w[1] == "binary_big_endian") format = Format::big;
            else bad(where + "unknown format '" + w[1] + "'");
            have_format = true;
        } else if (w[0] == "element") {
            char *stop = nullptr;
            const unsigned long long n = w.size() == 3 ? std::strtoull(w[2].c_str(), &stop, 10) : 0;
            if (w.size() != 3 || *stop || w[2][0] == '-') bad(where + "an element needs a name and a count");
            elements.push_back({w[1], static_cast<size_t>(n), {}});
        } else if (w[0] == "property") {
            if (elements.empty()) bad(where + "a property before any element");
            Property p;
            if (w.size() == 5 && w[1] == "list") {
                p.count = type_of(w[2]);
                p.type = type_of(w[3]);
                p.name = w[4];
                if (p.count == Type::none || p.type == Type::none) bad(where + "unknown type in '" + line + "'");
                if (p.count == Type::f32 || p.count == Type::f64) bad(where + "a list length of a floating type");
            } else if (w.size() == 3) {
                p.type = type_of(w[1]);
                p.name = w[2];
                if (p.type == Type::none) bad(where + "unknown type '" + w[1] + "'");
            } else {
                bad(where + "malformed property '" + line + "'");
            }
            elements.back().props.push_back(p);
        } else {
            bad(where + "unknown keyword '" + w[0] + "'");
        }
    }
    if (!have_format) bad("the header has no format line");

    Mesh m;
    bool have_vertices = false, have_faces = false;
    Body body{path, bytes.data() + at, bytes.data() + bytes.size(), format};
    std::vector<uint32_t> poly;
    for (const Element &e : elements) {
        body.element = e.name.c_str();
        if (e.props.empty()) continue;  // nothing to read, however many items
        int x = -1, y = -1, z = -1, faces = -1;
        for (size_t i = 0; i < e.props.size(); ++i) {
            const Property &p = e.props[i];
            if (e.name == "vertex" && p.count == Type::none) {
                if (p.name == "x") x = int(i);
                if (p.name == "y") y = int(i);
                if (p.name == "z") z = int(i);
            }
            if (p.count != Type::none && ((e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index")) ||
                                          (e.name == "tristrips" && p.name == "vertex_indices")))
                faces = int(i);
        }
        const bool vertices = e.name == "vertex";
        if (vertices) {
            if (x < 0 || y < 0 || z < 0) bad("the vertex element lacks an x, y or z property");
            if (have_vertices) bad("two vertex elements");
            have_vertices = true;
            // Reserve no more than the bytes left could hold.
            m.positions.reserve(3 * std::min(e.count, size_t(body.end - body.p)));
        }
        if (faces >= 0) have_faces = true;
        const bool strips = e.name == "tristrips";
        double xyz[3] = {0, 0, 0};
        for (body.item = 0; body.item < e.count; ++body.item) {
            for (size_t i = 0; i < e.props.size(); ++i) {
                const Property &p = e.props[i];
                if (p.count == Type::none) {
                    const double v = body.next(p.type);
                    if (int(i) == x) xyz[0] = v;
                    else if (int(i) == y) xyz[1] = v;
                    else if (int(i) == z) xyz[2] = v;
                    continue;
                }
                const size_t n = body.length(p.count);
                if (int(i) != faces) {
                    for (size_t k = 0; k < n; ++k) body.next(p.type);
                    continue;
                }
                poly.clear();
                for (size_t k = 0; k < n; ++k) {
                    const double v = body.next(p.type);
                    if (strips && v == -1) {
                        poly.push_back(UINT32_MAX);  // a strip ends here
                        continue;
                    }
                    if (!(v >= 0 && v <= double(UINT32_MAX - 1) && v == double(uint32_t(v))))
                        body.fail("a face index is not a vertex number");
                    poly.push_back(static_cast<uint32_t>(v));
                }
                if (!strips) {
                    if (n < 3) body.fail("a face has fewer than 3 vertices");
                    add_polygon(m, poly, path);
                    continue;
                }
                // Triangle t of a strip (from 0; k = t + 3 vertices read) is
                // (p[t], p[t+1], p[t+2]) with its first two swapped for odd
                // t; those with a repeated vertex only join strips.
                size_t k = 0;
                for (size_t j = 0; j < poly.size(); ++j) {
                    if (poly[j] == UINT32_MAX) {
                        k = 0;
                        continue;
                    }
                    if (++k < 3) continue;
                    uint32_t a = poly[j - 2], b = poly[j - 1];
                    const uint32_t c = poly[j];
                    if (k % 2 == 0) std::swap(a, b);
                    if (a != b && b != c && a != c) m.indices.insert(m.indices.end(), {a, b, c});
                }
            }
            if (vertices)
                for (double v : xyz) m.positions.push_back(to_coordinate(v, path));
        }
    }
    if (!have_vertices) bad("no vertex element");
    if (!have_faces) file_error(ErrorCode::empty_mesh, path, "PLY: no face or tristrips element (a point cloud?)");
    return m;  // load_mesh checks the indices
}

}  // namespace srm
