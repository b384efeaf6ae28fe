// mesh_io.cpp - reading and writing mesh files (OBJ, STL, OFF, .m, .js),
// and files as bytes. PLY lives in ply_io.cpp, glTF and GLB in gltf_io.cpp.
//
// Every reader takes the whole file as bytes and reports what is wrong in
// srm::Error, with the path and a code; none prints anything.
#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "mesh_internal.hpp"

namespace srm {

void file_error(ErrorCode code, const std::string &path, const std::string &what) {
    throw Error(path + ": " + what, code, path);
}

namespace {

std::FILE *open_for_reading(const std::string &path) {
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        throw Error("cannot open '" + path + "': " + std::strerror(errno), ErrorCode::cannot_open, path);
    if (S_ISDIR(st.st_mode)) throw Error("cannot open '" + path + "': it is a directory", ErrorCode::cannot_open, path);
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error("cannot open '" + path + "': " + std::strerror(errno), ErrorCode::cannot_open, path);
    return f;
}

}  // namespace

std::vector<uint8_t> read_file(const std::string &path) {
    std::FILE *f = open_for_reading(path);
    std::vector<uint8_t> bytes;
    uint8_t buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    const bool failed = std::ferror(f) != 0;
    std::fclose(f);
    if (failed) throw Error("error while reading '" + path + "'", ErrorCode::cannot_open, path);
    return bytes;
}

namespace {

[[noreturn]] void write_error(const std::string &path, const std::string &why) {
    throw Error("cannot write '" + path + "': " + why, ErrorCode::cannot_write, path);
}

std::string directory_of(const std::string &path) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

// A name beside `path` for a file being written.
std::string temporary_for(const std::string &path) { return path + ".tmp" + std::to_string(getpid()); }

bool is_special(const std::string &path) {  // an existing file that is not a regular one (/dev/null)
    struct stat st;
    return stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

}  // namespace

void check_writable(const std::string &path) {
    if (path.empty()) write_error(path, "no file name");
    struct stat st;
    if (stat(path.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode)) write_error(path, "it is a directory");
        if (!S_ISREG(st.st_mode)) {
            if (access(path.c_str(), W_OK) != 0) write_error(path, std::strerror(errno));
            return;
        }
    }
    const std::string dir = directory_of(path);
    if (stat(dir.c_str(), &st) != 0) write_error(path, "the directory '" + dir + "' does not exist");
    if (!S_ISDIR(st.st_mode)) write_error(path, "'" + dir + "' is not a directory");
    // What counts is whether a file can be made there (permissions, a
    // read-only file system), so make one and take it away again.
    const std::string tmp = temporary_for(path);
    const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0666);
    if (fd < 0) write_error(path, std::strerror(errno));
    close(fd);
    unlink(tmp.c_str());
}

void write_file(const std::string &path, const std::vector<uint8_t> &bytes) {
    // Straight into a device or a pipe; anything else through a temporary
    // beside it, renamed over `path` once complete.
    const bool direct = is_special(path);
    const std::string tmp = direct ? path : temporary_for(path);
    std::FILE *f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        const int e = errno;
        check_writable(path);  // the clearer message, if it finds one
        write_error(path, std::strerror(e));
    }
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int e = errno;
    if (std::fclose(f) != 0 || !ok) {
        if (!direct) std::remove(tmp.c_str());
        write_error(path, std::strerror(ok ? errno : e));
    }
    if (!direct && std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e2 = errno;
        std::remove(tmp.c_str());
        write_error(path, std::strerror(e2));
    }
}

std::string lower_extension(const std::string &path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of("/\\");
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

float to_coordinate(double v, const std::string &path) {
    if (!(std::fabs(v) <= FLT_MAX)) file_error(ErrorCode::malformed_file, path, "a coordinate (" + std::to_string(v) + ") is no float");
    return static_cast<float>(v);
}

void add_polygon(Mesh &m, const std::vector<uint32_t> &poly, const std::string &where) {
    if (poly.size() < 3) throw Error(where + ": a face has fewer than 3 vertices", ErrorCode::malformed_file, where);
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
        m.indices.push_back(poly[0]);
        m.indices.push_back(poly[k]);
        m.indices.push_back(poly[k + 1]);
    }
}

void check_indices(const Mesh &m, const std::string &where) {
    const size_t n = m.num_vertices();
    for (uint32_t i : m.indices)
        if (i >= n) throw Error(where + ": face index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " vertices)");
}

namespace {

// The file as text, refused when empty.
std::string text_of(const std::string &path) {
    const std::vector<uint8_t> bytes = read_file(path);
    if (bytes.empty()) file_error(ErrorCode::empty_mesh, path, "the file is empty");
    return std::string(bytes.begin(), bytes.end());
}

// Whitespace-separated words of a line.
std::vector<std::string> split(const std::string &line) {
    std::vector<std::string> w;
    std::istringstream s(line);
    std::string x;
    while (s >> x) w.push_back(x);
    return w;
}

bool parse_number(const std::string &w, double *v) {
    char *end = nullptr;
    *v = std::strtod(w.c_str(), &end);
    return end != w.c_str() && !*end && std::isfinite(*v);
}

// OBJ: `v x y z [w | r g b]` and `f a b c ...` whose corners are `v`,
// `v/vt`, `v//vn` or `v/vt/vn`, negative numbers counting back from the
// last vertex; lines ending in a backslash continue on the next. The rest
// (vt, vn, o, g, s, usemtl, mtllib, l, p, ...) is ignored.
Mesh load_obj(const std::string &path) {
    const std::string text = text_of(path);
    Mesh m;
    std::vector<uint32_t> poly;
    size_t at = 0, line_no = 0;
    while (at < text.size()) {
        const size_t first = line_no + 1;
        std::string line;
        for (;;) {  // one logical line
            size_t eol = text.find('\n', at);
            if (eol == std::string::npos) eol = text.size();
            std::string part = text.substr(at, eol - at);
            at = eol + 1;
            ++line_no;
            if (!part.empty() && part.back() == '\r') part.pop_back();
            if (!part.empty() && part.back() == '\\' && at < text.size()) {
                part.back() = ' ';
                line += part;
                continue;
            }
            line += part;
            break;
        }
        const size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        const std::vector<std::string> w = split(line);
        if (w.empty()) continue;
        const std::string where = "OBJ line " + std::to_string(first) + ": ";
        if (w[0] == "v") {
            double xyz[3];
            if (w.size() < 4 || !parse_number(w[1], &xyz[0]) || !parse_number(w[2], &xyz[1]) || !parse_number(w[3], &xyz[2]))
                file_error(ErrorCode::malformed_file, path, where + "a vertex needs three numbers: '" + line + "'");
            for (double v : xyz) m.positions.push_back(to_coordinate(v, path));
        } else if (w[0] == "f") {
            poly.clear();
            const long n = static_cast<long>(m.num_vertices());
            for (size_t k = 1; k < w.size(); ++k) {
                char *end = nullptr;
                errno = 0;
                const long i = std::strtol(w[k].c_str(), &end, 10);
                if (end == w[k].c_str() || (*end && *end != '/') || errno || i == 0)
                    file_error(ErrorCode::malformed_file, path, where + "'" + w[k] + "' is not a vertex number");
                const long v = i < 0 ? n + i : i - 1;
                if (v < 0 || v > long(UINT32_MAX) - 1)
                    file_error(ErrorCode::malformed_file, path,
                               where + "vertex " + w[k] + " is out of range (" + std::to_string(n) + " vertices so far)");
                poly.push_back(static_cast<uint32_t>(v));
            }
            if (poly.size() < 3) file_error(ErrorCode::malformed_file, path, where + "a face has fewer than 3 vertices");
            add_polygon(m, poly, path);
        }
    }
    return m;
}

// STL, binary (an 80-byte header, a count, 50 bytes a triangle) when the
// size fits the count, else ASCII (`solid`, facets of `vertex x y z`).
// Corners with identical coordinates become one vertex.
Mesh load_stl(const std::string &path) {
    const std::vector<uint8_t> bytes = read_file(path);
    if (bytes.empty()) file_error(ErrorCode::empty_mesh, path, "the file is empty");
    Mesh m;
    std::map<std::array<float, 3>, uint32_t> vertex_of;
    auto corner = [&](const float p[3]) {
        const std::array<float, 3> key = {p[0] == 0 ? 0.0f : p[0], p[1] == 0 ? 0.0f : p[1], p[2] == 0 ? 0.0f : p[2]};
        auto it = vertex_of.emplace(key, static_cast<uint32_t>(m.num_vertices()));
        if (it.second) m.positions.insert(m.positions.end(), key.begin(), key.end());
        return it.first->second;
    };
    uint32_t count = 0;
    if (bytes.size() >= 84) std::memcpy(&count, &bytes[80], 4);  // little-endian, as the host
    if (bytes.size() >= 84 && bytes.size() == 84 + 50 * uint64_t(count)) {
        for (uint32_t t = 0; t < count; ++t) {
            const uint8_t *p = &bytes[84 + 50 * size_t(t) + 12];
            uint32_t tri[3];
            for (int c = 0; c < 3; ++c) {
                float v[3];
                std::memcpy(v, p + 12 * c, 12);
                if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
                    file_error(ErrorCode::malformed_file, path, "binary STL: triangle " + std::to_string(t + 1) + " has a coordinate that is not a number");
                tri[c] = corner(v);
            }
            m.indices.insert(m.indices.end(), tri, tri + 3);
        }
        return m;
    }
    const std::string text(bytes.begin(), bytes.end());
    if (text.compare(0, 5, "solid") == 0 && text.find('\0') != std::string::npos)
        file_error(ErrorCode::malformed_file, path,
                   "binary STL (its header begins with 'solid'), but " + std::to_string(bytes.size()) +
                       " bytes do not fit its " + std::to_string(count) + " triangles (" +
                       std::to_string(84 + 50 * uint64_t(count)) + " bytes)");
    std::istringstream in(text);
    std::string w;
    if (!(in >> w) || w != "solid") {
        if (bytes.size() >= 84)
            file_error(ErrorCode::malformed_file, path,
                       "not an STL file: no 'solid' for ASCII, and " + std::to_string(bytes.size()) +
                           " bytes is not a binary STL of " + std::to_string(count) + " triangles (" +
                           std::to_string(84 + 50 * uint64_t(count)) + " bytes)");
        file_error(ErrorCode::malformed_file, path, "not an STL file (too short for binary, no 'solid' for ASCII)");
    }
    std::string line;
    std::getline(in, line);  // the solid's name
    std::vector<uint32_t> poly;
    size_t facets = 0;
    while (in >> w) {
        if (w == "facet") {
            poly.clear();
            ++facets;
        } else if (w == "vertex") {
            double v[3];
            std::string x[3];
            if (!(in >> x[0] >> x[1] >> x[2]) || !parse_number(x[0], &v[0]) || !parse_number(x[1], &v[1]) || !parse_number(x[2], &v[2]))
                file_error(ErrorCode::malformed_file, path, "ASCII STL: facet " + std::to_string(facets) + ": a vertex needs three numbers");
            const float f[3] = {to_coordinate(v[0], path), to_coordinate(v[1], path), to_coordinate(v[2], path)};
            poly.push_back(corner(f));
        } else if (w == "endfacet") {
            if (poly.size() < 3)
                file_error(ErrorCode::malformed_file, path, "ASCII STL: facet " + std::to_string(facets) + " has fewer than 3 vertices");
            add_polygon(m, poly, path);
            poly.clear();
        } else if (w == "endsolid") {
            std::getline(in, line);
        } else if (w == "solid") {  // several solids in one file
            std::getline(in, line);
        }
    }
    if (!poly.empty()) file_error(ErrorCode::malformed_file, path, "ASCII STL: the file ends inside a facet");
    return m;
}

// Tokenizer that skips '#' comments, for OFF.
struct Words {
    std::istream &in;
    explicit Words(std::istream &s) : in(s) {}
    bool next(std::string &w) {
        while (in >> w) {
            if (w[0] != '#') return true;
            std::string rest;
            std::getline(in, rest);
        }
        return false;
    }
};

// OFF and its variants [ST][C][N]OFF: a vertex line's values past x y z
// (normal, colour, texture coordinate) and a face's colour are skipped.
Mesh load_off(const std::string &path) {
    const std::string text = text_of(path);
    std::istringstream f(text);
    Words words(f);
    std::string w;
    auto bad = [&](const std::string &what) { file_error(ErrorCode::malformed_file, path, "OFF: " + what); };
    if (!words.next(w) || w.size() < 3 || w.compare(w.size() - 3, 3, "OFF") != 0)
        bad("no OFF header (the file begins with '" + w.substr(0, 20) + "')");
    std::string prefix = w.substr(0, w.size() - 3);
    const bool extras = !prefix.empty();
    if (prefix.compare(0, 2, "ST") == 0) prefix.erase(0, 2);
    if (!prefix.empty() && prefix[0] == 'C') prefix.erase(0, 1);
    if (!prefix.empty() && prefix[0] == 'N') prefix.erase(0, 1);
    if (!prefix.empty())
        file_error(ErrorCode::unsupported_format, path, "OFF variant '" + w + "' is not read (only [ST][C][N]OFF in 3D)");
    auto number = [&](const char *what) {
        if (!words.next(w)) bad(std::string("the file ends before ") + what);
        double v;
        if (!parse_number(w, &v)) bad("expected a number, found '" + w + "'");
        return v;
    };
    if (words.next(w)) {
        if (w == "BINARY") file_error(ErrorCode::unsupported_format, path, "binary OFF is not read");
        f.clear();
        f.seekg(-static_cast<long>(w.size()), std::ios::cur);
    }
    const double nv = number("the vertex count"), nf = number("the face count");
    number("the edge count");
    // Each vertex takes six characters at the least, each face eight.
    if (nv < 0 || nf < 0 || nv != std::floor(nv) || nf != std::floor(nf) || 6 * nv + 8 * nf > double(text.size()))
        bad("the counts (" + std::to_string(long(nv)) + " vertices, " + std::to_string(long(nf)) +
            " faces) do not fit a file of " + std::to_string(text.size()) + " bytes");
    Mesh m;
    m.positions.resize(3 * static_cast<size_t>(nv));
    std::string rest;
    for (size_t i = 0; i < static_cast<size_t>(nv); ++i) {
        for (int c = 0; c < 3; ++c) m.positions[3 * i + c] = to_coordinate(number("all vertices are read"), path);
        if (extras) std::getline(f, rest);
    }
    std::vector<uint32_t> poly;
    for (size_t i = 0; i < static_cast<size_t>(nf); ++i) {
        const double k = number("all faces are read");
        if (k < 3 || k > 1e6 || k != std::floor(k)) bad("face " + std::to_string(i + 1) + " has an impossible vertex count");
        poly.resize(static_cast<size_t>(k));
        for (uint32_t &v : poly) {
            const double x = number("all faces are read");
            if (x < 0 || x >= nv || x != std::floor(x)) bad("face " + std::to_string(i + 1) + ": index out of range");
            v = static_cast<uint32_t>(x);
        }
        add_polygon(m, poly, path);
        std::getline(f, rest);  // optional per-face colour
    }
    return m;
}

// Hoppe's .m: "Vertex id x y z {...}" and "Face id v1 v2 v3 {...}" with
// arbitrary positive ids.
Mesh load_hoppe_m(const std::string &path) {
    std::istringstream f(text_of(path));
    Mesh m;
    std::vector<std::pair<long, std::vector<long>>> faces;
    std::vector<std::pair<long, size_t>> ids;  // id -> vertex
    std::string line;
    while (std::getline(f, line)) {
        std::istringstream s(line.substr(0, line.find('{')));
        std::string kind;
        if (!(s >> kind) || kind[0] == '#') continue;
        if (kind == "Vertex") {
            long id;
            float x, y, z;
            if (!(s >> id >> x >> y >> z)) file_error(ErrorCode::malformed_file, path, "malformed Vertex line: " + line);
            ids.emplace_back(id, m.num_vertices());
            m.positions.insert(m.positions.end(), {x, y, z});
        } else if (kind == "Face") {
            long id, v;
            std::vector<long> poly;
            if (!(s >> id)) file_error(ErrorCode::malformed_file, path, "malformed Face line: " + line);
            while (s >> v) poly.push_back(v);
            faces.emplace_back(id, poly);
        }
    }
    std::sort(ids.begin(), ids.end());
    std::vector<uint32_t> poly;
    for (const auto &face : faces) {
        poly.clear();
        for (long v : face.second) {
            auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(v, size_t(0)));
            if (it == ids.end() || it->first != v)
                file_error(ErrorCode::malformed_file, path, "face uses unknown vertex id " + std::to_string(v));
            poly.push_back(static_cast<uint32_t>(it->second));
        }
        add_polygon(m, poly, path);
    }
    return m;
}

// npm mesh modules: `exports.positions=[[x,y,z],...]` and
// `exports.cells=[[a,b,c],...]` (the convention of packages like `bunny`).
Mesh load_js_module(const std::string &path) {
    const std::string text = text_of(path);
    auto numbers = [&](const char *key) {
        const size_t at = text.find(key);
        if (at == std::string::npos) file_error(ErrorCode::malformed_file, path, std::string("no '") + key + "' in this module");
        size_t p = text.find('[', at);
        std::vector<double> out;
        int depth = 0;
        for (; p < text.size(); ++p) {
            const char c = text[p];
            if (c == '[') ++depth;
            else if (c == ']') {
                if (--depth == 0) break;
            } else if (c == '-' || c == '.' || (c >= '0' && c <= '9')) {
                char *end = nullptr;
                const double v = std::strtod(text.c_str() + p, &end);
                if (end == text.c_str() + p) continue;  // a lone '-' or '.', not a number
                out.push_back(v);
                p = size_t(end - text.c_str()) - 1;
            }
        }
        if (depth != 0) file_error(ErrorCode::malformed_file, path, std::string("'") + key + "' does not close");
        return out;
    };
    const std::vector<double> pos = numbers("positions"), cells = numbers("cells");
    if (pos.size() % 3 || cells.size() % 3) file_error(ErrorCode::malformed_file, path, "positions or cells are not triples");
    Mesh m;
    for (double v : pos) m.positions.push_back(to_coordinate(v, path));
    for (double v : cells) {
        if (v < 0 || v != std::floor(v) || v > double(UINT32_MAX))
            file_error(ErrorCode::malformed_file, path, "a cell index is not a non-negative integer");
        m.indices.push_back(static_cast<uint32_t>(v));
    }
    return m;
}

std::vector<uint8_t> obj_bytes(const Mesh &m) {
    std::string s;
    char line[96];
    for (size_t i = 0; i < m.num_vertices(); ++i) {
        const int n = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", m.positions[3 * i], m.positions[3 * i + 1],
                                    m.positions[3 * i + 2]);
        s.append(line, size_t(n));
    }
    for (size_t i = 0; i < m.num_faces(); ++i) {
        const int n = std::snprintf(line, sizeof line, "f %u %u %u\n", m.indices[3 * i] + 1, m.indices[3 * i + 1] + 1,
                                    m.indices[3 * i + 2] + 1);
        s.append(line, size_t(n));
    }
    return std::vector<uint8_t>(s.begin(), s.end());
}

std::vector<uint8_t> ply_bytes(const Mesh &m) {
    std::ostringstream h;
    h << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.num_vertices()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.num_faces()
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
    const std::string head = h.str();
    std::vector<uint8_t> out(head.begin(), head.end());
    // The machines we build for are little-endian; PLY asks for it here.
    const uint8_t *p = reinterpret_cast<const uint8_t *>(m.positions.data());
    out.insert(out.end(), p, p + m.positions.size() * 4);
    for (size_t i = 0; i < m.num_faces(); ++i) {
        out.push_back(3);
        const uint8_t *f = reinterpret_cast<const uint8_t *>(&m.indices[3 * i]);
        out.insert(out.end(), f, f + 12);
    }
    return out;
}

}  // namespace

Mesh load_mesh(const std::string &path) {
    const std::string ext = lower_extension(path);
    Mesh (*reader)(const std::string &) = ext == "obj"                    ? load_obj
                                          : ext == "ply"                  ? load_ply
                                          : ext == "stl"                  ? load_stl
                                          : ext == "off"                  ? load_off
                                          : ext == "m"                    ? load_hoppe_m
                                          : ext == "gltf" || ext == "glb" ? load_gltf
                                          : ext == "js"                   ? load_js_module
                                                                          : nullptr;
    if (!reader)
        file_error(ErrorCode::unsupported_format, path,
                   (ext.empty() ? std::string("no file extension") : "unknown mesh format '." + ext + "'") +
                       " (use obj, ply, stl, off, m, gltf, glb or js)");
    // cannot_open and an empty file before any format's complaint
    std::FILE *f = open_for_reading(path);
    const bool empty = std::fgetc(f) == EOF;
    std::fclose(f);
    if (empty) file_error(ErrorCode::empty_mesh, path, "the file is empty");
    Mesh m = reader(path);
    const size_t n = m.num_vertices();
    for (uint32_t i : m.indices)
        if (i >= n)
            file_error(ErrorCode::malformed_file, path,
                       "face index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " vertices)");
    for (float x : m.positions)
        if (!std::isfinite(x)) file_error(ErrorCode::malformed_file, path, "a coordinate is not a finite number");
    if (m.num_faces() == 0) file_error(ErrorCode::empty_mesh, path, "the file holds no triangles");
    return m;
}

void save_mesh(const std::string &path, const Mesh &mesh) {
    const std::string ext = lower_extension(path);
    if (ext == "obj") write_file(path, obj_bytes(mesh));
    else if (ext == "ply") write_file(path, ply_bytes(mesh));
    else if (ext == "glb") write_file(path, glb_bytes(mesh));
    else file_error(ErrorCode::unsupported_format, path, "cannot write '." + ext + "' (use obj, ply or glb)");
}

}  // namespace srm
