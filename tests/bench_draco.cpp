// bench_draco.cpp - decode speed against libdraco, measured in the same run:
// the C99 Draco decoder on base-mesh streams, and the whole container
// decoder against libdraco decoding the same semi-regular mesh coded
// single-rate; with throughput, workspace, heap calls during decode (malloc
// is interposed in this binary), encoder time and the decoder's code size.
//
//   bench_draco [--json FILE] [--size-dir DIR] [--smoke] [MESH...]
//
// MESH defaults to the largest shared meshes (a generated icosphere when they
// are absent); --size-dir reads the code sizes `make size` wrote there;
// --smoke: one generated mesh, 3 repetitions (checks that the benchmark runs).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "draco/compression/decode.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"

// ---- heap calls: malloc and friends interposed, counted while enabled ------

namespace {
std::atomic<bool> g_count_heap{false};
std::atomic<unsigned long> g_heap_calls{0};
inline void count_heap() {
    if (g_count_heap.load(std::memory_order_relaxed)) g_heap_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

// The sanitizers bring their own allocator; counting is off there.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define SRM_BENCH_COUNTS_HEAP 1
extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);
void __libc_free(void *);
void *malloc(size_t n) {
    count_heap();
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t s) {
    count_heap();
    return __libc_calloc(n, s);
}
void *realloc(void *p, size_t n) {
    count_heap();
    return __libc_realloc(p, n);
}
void free(void *p) {
    if (p) count_heap();
    __libc_free(p);
}
void *memalign(size_t a, size_t n) {
    count_heap();
    return __libc_memalign(a, n);
}
void *aligned_alloc(size_t a, size_t n) {
    count_heap();
    return __libc_memalign(a, n);
}
int posix_memalign(void **p, size_t a, size_t n) {
    count_heap();
    *p = __libc_memalign(a, n);
    return *p ? 0 : 12; /* ENOMEM */
}
}
#else
#define SRM_BENCH_COUNTS_HEAP 0
#endif

namespace {

double now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int g_reps = 15;

template <class F>
double median_seconds(int reps, F f) {
    std::vector<double> t;
    for (int i = 0; i < reps; ++i) {
        const double t0 = now();
        f();
        t.push_back(now() - t0);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

// Heap calls of one run of f.
template <class F>
unsigned long heap_calls(F f) {
    g_heap_calls = 0;
    g_count_heap = true;
    f();
    g_count_heap = false;
    return g_heap_calls.load();
}

std::string json_str(const std::string &s) {
    std::string o = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        o += c;
    }
    return o + "\"";
}

std::vector<std::string> g_json_base, g_json_container;

void bench(const std::string &name, const srm::Mesh &mesh, const srm::DracoOptions &o, const char *label) {
    const std::vector<uint8_t> stream = srm::encode_draco(mesh, o);
    srm_draco_info info;
    if (srm_draco_probe(stream.data(), stream.size(), &info) != SRM_OK) throw srm::Error("probe failed");
    std::vector<uint8_t> ws(srm_draco_workspace_size(&info));
    std::vector<float> xyz(3 * mesh.num_vertices());
    srm_draco_mesh m;
    const double ours = median_seconds(g_reps, [&] {
        if (srm_draco_decode(stream.data(), stream.size(), ws.data(), ws.size(), &m) != SRM_OK) throw srm::Error("decode failed");
        srm_grid_to_float(&m.grid, m.positions, m.info.num_points, xyz.data());
    });
    bool libdraco_ok = true;
    const double theirs = median_seconds(g_reps, [&] {
        draco::DecoderBuffer buf;
        buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
        draco::Decoder dec;
        libdraco_ok = dec.DecodeMeshFromBuffer(&buf).ok();
    });
    std::printf("%-34s %-26s %7zu %8zu %9.3f %9.3f %7.2f %8.1f %7.1f\n", name.c_str(), label, mesh.num_faces(),
                stream.size(), ours * 1e3, libdraco_ok ? theirs * 1e3 : 0.0, libdraco_ok ? theirs / ours : 0.0,
                mesh.num_vertices() / ours / 1e6, static_cast<double>(ws.size()) / mesh.num_vertices());
    char j[512];
    std::snprintf(j, sizeof j,
                  "{\"mesh\": %s, \"coding\": %s, \"faces\": %zu, \"bytes\": %zu, \"srmesh_ms\": %.4f, \"libdraco_ms\": %.4f, "
                  "\"ratio\": %.3f}",
                  json_str(name).c_str(), json_str(label).c_str(), mesh.num_faces(), stream.size(), ours * 1e3,
                  libdraco_ok ? theirs * 1e3 : 0.0, libdraco_ok ? theirs / ours : 0.0);
    g_json_base.push_back(j);
}

// The whole container: encode once (timed: encoder time per input face),
// then srm_decoder_init + feed of every index part and chunk + reconstruct at the finest
// level, against libdraco decoding the same semi-regular mesh (the full-rate
// decode) coded single-rate by libdraco (edgebreaker, parallelogram, at the
// container's grid bits).
void bench_container(const std::string &name, const srm::Mesh &mesh) {
    srm::EncodeOptions eo;
    srm::EncodeReport rep;
    const double t0 = now();
    const std::vector<uint8_t> file = srm::encode(mesh, eo, &rep);
    const double enc_s = now() - t0;
    srm_info info;
    if (srm_read_header(file.data(), file.size(), &info) != SRM_OK) throw srm::Error("header");
    const uint32_t L = info.levels;
    std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, L));
    srm_mesh out{};
    auto decode = [&] {
        srm_decoder *d = nullptr;
        uint64_t taken = 0;
        if (srm_decoder_init(&d, ws.data(), ws.size(), file.data(), info.head_size, L) != SRM_OK ||
            srm_decoder_feed_stream(d, info.head_size, file.data() + info.head_size, file.size() - info.head_size,
                                    &taken) != SRM_OK ||
            taken != file.size() - info.head_size || srm_decoder_reconstruct(d, &out) != SRM_OK)
            throw srm::Error("container decode failed");
    };
    decode();
    const srm::Mesh semi = srm::decode_full(file, L);
    srm::DracoOptions dopt;
    dopt.quantization_bits = eo.grid_bits;  // the container's grid
    const std::vector<uint8_t> stream = srm::encode_draco(semi, dopt);
    bool libdraco_ok = true;
    auto draco_decode = [&] {
        draco::DecoderBuffer buf;
        buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
        draco::Decoder dec;
        libdraco_ok = dec.DecodeMeshFromBuffer(&buf).ok() && libdraco_ok;
    };
    const unsigned long ours_heap = heap_calls(decode), theirs_heap = heap_calls(draco_decode);
    // Interleaved, so that both see the same machine.
    std::vector<double> a, b;
    for (int i = 0; i < g_reps; ++i) {
        a.push_back(median_seconds(1, decode));
        b.push_back(median_seconds(1, draco_decode));
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    const double ours = a[a.size() / 2], theirs = b[b.size() / 2];
    const double V = out.num_vertices, wsv = double(ws.size()) / V;
    const double ratio = libdraco_ok ? theirs / ours : 0.0;
    const std::string heap = SRM_BENCH_COUNTS_HEAP ? std::to_string(ours_heap) : "-";
    const std::string heap_d = SRM_BENCH_COUNTS_HEAP ? std::to_string(theirs_heap) : "-";
    std::printf("%-34s %7u %8zu %8zu %8.2f %8.2f %6.2f %8.2f %7.1f %7.1f %5s %6s %7.2f %7.1f\n", name.c_str(), out.num_vertices,
                file.size(), stream.size(), ours * 1e3, theirs * 1e3, ratio, V / ours / 1e6, double(file.size()) / ours / 1e6,
                wsv, heap.c_str(), heap_d.c_str(), enc_s, enc_s / double(rep.input_faces) * 1e6);
    char j[1024];
    std::snprintf(j, sizeof j,
                  "{\"mesh\": %s, \"input_faces\": %zu, \"levels\": %u, \"output_vertices\": %u, \"output_faces\": %u, "
                  "\"container_bytes\": %zu, \"draco_bytes\": %zu, \"srmesh_ms\": %.4f, \"libdraco_ms\": %.4f, \"ratio\": %.3f, "
                  "\"mvertices_per_s\": %.3f, \"mbytes_per_s\": %.3f, \"workspace_bytes\": %zu, "
                  "\"workspace_bytes_per_vertex\": %.2f, \"heap_calls_srmesh\": %s, \"heap_calls_libdraco\": %s, "
                  "\"encode_s\": %.3f, \"encode_us_per_face\": %.3f}",
                  json_str(name).c_str(), rep.input_faces, L, out.num_vertices, out.num_faces, file.size(), stream.size(),
                  ours * 1e3, theirs * 1e3, ratio, V / ours / 1e6, double(file.size()) / ours / 1e6, ws.size(), wsv,
                  SRM_BENCH_COUNTS_HEAP ? heap.c_str() : "null", SRM_BENCH_COUNTS_HEAP ? heap_d.c_str() : "null", enc_s,
                  enc_s / double(rep.input_faces) * 1e6);
    g_json_container.push_back(j);
    if (SRM_BENCH_COUNTS_HEAP && ours_heap != 0) throw srm::Error("the container decoder called the heap");
}

// "TOTALS" of `size -t` output as `make size` saved it: text, data, bss.
bool read_size(const std::string &path, unsigned long v[3]) {
    std::FILE *f = std::fopen(path.c_str(), "r");
    if (!f) return false;
    char line[512];
    bool ok = false;
    while (std::fgets(line, sizeof line, f))
        if (std::strstr(line, "TOTALS") && std::sscanf(line, "%lu %lu %lu", &v[0], &v[1], &v[2]) == 3) ok = true;
    std::fclose(f);
    return ok;
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> files;
    std::string json, size_dir;
    bool smoke = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--json" && i + 1 < argc) json = argv[++i];
        else if (a == "--size-dir" && i + 1 < argc) size_dir = argv[++i];
        else if (a == "--smoke") smoke = true;
        else if (a == "--help" || a == "-h") {
            std::printf("usage: bench_draco [--json FILE] [--size-dir DIR] [--smoke] [MESH...]\n");
            return 0;
        } else files.push_back(a);
    }
    if (smoke) g_reps = 3;
    if (files.empty() && !smoke)
        for (const char *f : {"../shared/meshes/horse.ply", "../shared/meshes/armadillo.obj", "../shared/meshes/bun_zipper.ply"})
            if (std::FILE *fp = std::fopen(f, "rb")) {
                std::fclose(fp);
                files.push_back(f);
            }
    try {
        std::vector<std::pair<std::string, srm::Mesh>> meshes;
        for (const std::string &f : files) meshes.emplace_back(f, srm::load_mesh(f));
        if (meshes.empty()) meshes.emplace_back("generated icosphere(" + std::string(smoke ? "4" : "6") + ")",
                                                srm::make_icosphere(smoke ? 4 : 6));

        std::printf("Container decode (init, every chunk, reconstruct at the finest level) against libdraco decoding\n");
        std::printf("the same semi-regular mesh coded single-rate (edgebreaker, parallelogram, the container's grid\n");
        std::printf("bits); median of %d interleaved runs, one core. ratio = libdraco time / srmesh time. Mvert/s:\n", g_reps);
        std::printf("output vertices; MB/s: container bytes; ws B/v: workspace bytes per output vertex; heap: calls\n");
        std::printf("to malloc/calloc/realloc/free during one decode; encode: one run, us per input face.\n\n");
        std::printf("%-34s %7s %8s %8s %8s %8s %6s %8s %7s %7s %5s %6s %7s %7s\n", "mesh", "verts", "srm B", "draco B",
                    "srm ms", "draco ms", "ratio", "Mvert/s", "MB/s", "ws B/v", "heap", "heap d", "enc s", "us/face");
        for (const auto &nm : meshes) bench_container(nm.first, nm.second);

        std::printf("\nDraco base-mesh decode, median of %d runs; libdraco measured in the same run.\n", g_reps);
        std::printf("ratio = libdraco time / srmesh time (above 1: srmesh is faster).\n\n");
        std::printf("%-34s %-26s %7s %8s %9s %9s %7s %8s %7s\n", "mesh", "coding", "faces", "bytes", "srm ms", "draco ms",
                    "ratio", "Mvert/s", "ws B/v");
        for (const auto &nm : meshes) {
            using O = srm::DracoOptions;
            O o;
            bench(nm.first, nm.second, o, "eb, parallelogram");
            if (smoke) continue;
            o.traversal = O::Traversal::valence;
            bench(nm.first, nm.second, o, "eb valence, parallelogram");
            o.prediction = O::Prediction::multi_parallelogram;
            o.speed = 1;
            bench(nm.first, nm.second, o, "eb valence, multi");
            o = O();
            o.method = O::Method::sequential;
            o.prediction = O::Prediction::difference;
            bench(nm.first, nm.second, o, "rANS, difference");
            o.compress_connectivity = false;
            o.entropy_code_positions = false;
            bench(nm.first, nm.second, o, "plain");
            o.compress_connectivity = true;
            o.entropy_code_positions = true;
            o.quantization_bits = 20;
            bench(nm.first, nm.second, o, "rANS, 20 bits");
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_draco: %s\n", e.what());
        return 1;
    }
    unsigned long x86[3] = {0, 0, 0}, m4[3] = {0, 0, 0};
    const bool have_x86 = !size_dir.empty() && read_size(size_dir + "/x86-64.txt", x86);
    const bool have_m4 = !size_dir.empty() && read_size(size_dir + "/m4.txt", m4);
    if (have_x86 || have_m4) {
        std::printf("\nDecoder code size at -Os (make size), bytes:\n");
        if (have_x86) std::printf("  x86-64 gcc:              text %lu, data %lu, bss %lu\n", x86[0], x86[1], x86[2]);
        if (have_m4) std::printf("  Cortex-M4 arm-none-eabi: text %lu, data %lu, bss %lu\n", m4[0], m4[1], m4[2]);
    }
    if (!json.empty()) {
        std::FILE *f = std::fopen(json.c_str(), "w");
        if (!f) {
            std::fprintf(stderr, "bench_draco: cannot write %s\n", json.c_str());
            return 1;
        }
        std::fprintf(f, "{\n  \"repetitions\": %d,\n  \"heap_counted\": %s,\n  \"container\": [\n", g_reps,
                     SRM_BENCH_COUNTS_HEAP ? "true" : "false");
        for (size_t i = 0; i < g_json_container.size(); ++i)
            std::fprintf(f, "    %s%s\n", g_json_container[i].c_str(), i + 1 < g_json_container.size() ? "," : "");
        std::fprintf(f, "  ],\n  \"base_mesh\": [\n");
        for (size_t i = 0; i < g_json_base.size(); ++i)
            std::fprintf(f, "    %s%s\n", g_json_base[i].c_str(), i + 1 < g_json_base.size() ? "," : "");
        std::fprintf(f, "  ],\n  \"code_size\": {");
        if (have_x86) std::fprintf(f, "\"x86_64\": {\"text\": %lu, \"data\": %lu, \"bss\": %lu}", x86[0], x86[1], x86[2]);
        if (have_m4) std::fprintf(f, "%s\"cortex_m4\": {\"text\": %lu, \"data\": %lu, \"bss\": %lu}", have_x86 ? ", " : "", m4[0],
                                  m4[1], m4[2]);
        std::fprintf(f, "}\n}\n");
        std::fclose(f);
        std::printf("\nwritten %s\n", json.c_str());
    }
    return 0;
}
