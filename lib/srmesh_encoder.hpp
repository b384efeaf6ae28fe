// srmesh_encoder.hpp - the host side of srmesh (C++17).
//
// Loads ordinary meshes, cleans and simplifies them, and writes the Draco
// base-mesh profile with libdraco. The embedded decoder is srmesh.h; this
// part links Draco, tinygltf and meshoptimizer and is not meant for devices.
//
// Errors are reported by throwing srm::Error: a message meant for people,
// and a code (and the file concerned, if any) for callers that branch.
#ifndef SRMESH_ENCODER_HPP
#define SRMESH_ENCODER_HPP

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace srm {

// What went wrong, for callers that branch on it. The values are stable.
enum class ErrorCode {
    other = 0,               // the rest: meshes the encoder cannot handle, internal errors
    cannot_open = 1,         // an input file is missing, unreadable or a directory
    cannot_write = 2,        // an output file cannot be created or written
    unsupported_format = 3,  // a file extension, or a variant of a format, that is not read
    malformed_file = 4,      // a file breaks its format: bad syntax, truncated, index out of range
    empty_mesh = 5,          // a well-formed file that holds no triangles
    bad_option = 6,          // an option outside its range (EncodeOptions, DracoOptions)
};

// The code's name as in the enum ("malformed_file"), never null.
const char *error_code_name(ErrorCode code);

struct Error : std::runtime_error {
    // The message names the file when there is one; `path` holds it alone.
    explicit Error(const std::string &message, ErrorCode code = ErrorCode::other, std::string path = {})
        : std::runtime_error(message), code(code), path(std::move(path)) {}
    ErrorCode code;
    std::string path;
};

// A triangle mesh: xyz positions and three vertex indices per face.
struct Mesh {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    size_t num_vertices() const { return positions.size() / 3; }
    size_t num_faces() const { return indices.size() / 3; }
};

// ---- files ---------------------------------------------------------------

// Reads, by the extension (any case):
//   .ply  ASCII or binary of either byte order; x, y, z of any scalar type;
//         faces (`vertex_indices` or `vertex_index`, any list types) or
//         `tristrips` (strips split at -1, every other triangle turned);
//         other properties and elements skipped
//   .obj  v and f lines (n-gons, negative indices, v/vt/vn forms; objects,
//         groups, materials, lines and the rest ignored)
//   .stl  ASCII or binary (identical corners merged)
//   .off  OFF, COFF, NOFF, CNOFF, STOFF (extra per-vertex values and face
//         colours skipped)
//   .m    Hoppe's Vertex / Face lines
//   .gltf .glb  every triangle primitive of the default scene (all meshes
//         when there is no scene), node transforms applied;
//         KHR_draco_mesh_compression primitives decoded with libdraco
//   .js   npm mesh modules such as `bunny` (`exports.positions`, `exports.cells`)
// Polygons are split into triangle fans. Throws srm::Error with the path
// and cannot_open, unsupported_format, malformed_file or empty_mesh.
// Prints nothing.
Mesh load_mesh(const std::string &path);

// Writes OBJ, PLY (binary little-endian) or GLB, chosen by the extension
// (unsupported_format for others, cannot_write when the file cannot be made).
void save_mesh(const std::string &path, const Mesh &mesh);

// Throws srm::Error (cannot_write, with the path) unless a file can be
// created at `path` now: its directory exists and is writable and `path` is
// not a directory. Leaves no file behind. For checks before long work.
void check_writable(const std::string &path);

// ---- generated meshes (for tests and for the demo) -----------------------

// Icosahedron split 1-to-4 `levels` times, projected on the unit sphere.
Mesh make_icosphere(int levels);
// Torus around the z axis: major radius R, minor radius r.
Mesh make_torus(int major_segments, int minor_segments, float R, float r);
// Icosphere with radial bumps: r = 1 + amplitude * sin(5x) sin(4y) sin(3z).
Mesh make_bumpy_sphere(int levels, float amplitude);
// Open height field z = 0.2 sin(3x) cos(2y) over [-1, 1]^2, n x n quads.
Mesh make_height_field(int n);
// Cube [-1, 1]^3 with n x n quads a side, each side bulged out by
// bulge (1 - u^2)(1 - v^2) over its (u, v) in [-1, 1]^2: twelve sharp,
// straight edges (creases) meeting at eight corners.
Mesh make_box(int n, float bulge);
// Random positions in [-1, 1]^3 and random faces of distinct vertices; not a
// manifold, only a stress test for coders.
Mesh make_random_mesh(uint32_t num_vertices, uint32_t num_faces, uint32_t seed);

// ---- cleaning (meshoptimizer) --------------------------------------------

// Merges vertices with bit-identical positions, drops faces that use a vertex
// twice and vertices no face uses.
Mesh weld(const Mesh &mesh);
// Simplifies towards target_faces faces, keeping open borders in place; it
// may stop above the target where borders or topology block collapses. The
// result is welded and compact.
Mesh simplify(const Mesh &mesh, size_t target_faces);

// ---- Draco base mesh ------------------------------------------------------

// Every libdraco option that shapes the stream, set explicitly so the result
// stays inside the profile whatever libdraco's defaults are.
struct DracoOptions {
    enum class Method { sequential, edgebreaker };
    enum class Traversal { standard, valence };  // edgebreaker symbol coding
    enum class Prediction { none, difference, parallelogram, multi_parallelogram };
    Method method = Method::edgebreaker;
    Traversal traversal = Traversal::standard;
    // parallelogram and multi_parallelogram (libdraco's constrained
    // multi-parallelogram) need the edgebreaker method.
    Prediction prediction = Prediction::parallelogram;
    int quantization_bits = 14;       // 8..20 in the profile
    bool compress_connectivity = true;  // sequential: entropy-coded index differences
    bool entropy_code_positions = true; // rANS-coded values (else plain)
    // libdraco speed 1..10: rANS precision and, for edgebreaker, the order of
    // the positions (below 1 libdraco orders them by prediction degree).
    int speed = 5;
};

// Encodes the mesh. The sequential method keeps faces and vertices in their
// order; edgebreaker renumbers both (decode the stream to learn the order).
std::vector<uint8_t> encode_draco(const Mesh &mesh, const DracoOptions &opts);

// Decoded by libdraco (for comparison with the C99 decoder): faces, integer
// grid positions (the attribute transform skipped) and dequantized floats.
struct DracoReference {
    std::vector<uint32_t> indices;
    std::vector<int32_t> grid;
    std::vector<float> positions;
};
DracoReference decode_draco_reference(const std::vector<uint8_t> &stream);

// ---- the container encoder ----------------------------------------------------

struct EncodeOptions {
    int base_faces = 0;          // target faces of the base mesh (0: automatic)
    int levels = 0;              // subdivision levels L, 1..8 (0: automatic)
    int grid_bits = 14;          // integer grid bits per axis, 8..20
    int base_bits = 0;           // the base mesh's bits, 8..grid_bits (0: automatic)
    // Wavelets as three values in the local frame of the coarse surface
    // (normal, along the edge, across it), as vectors (magnitude and an
    // octahedral direction of dir_bits bits per axis at most, 1..12), or
    // (best) both tried and the one kept whose prefixes come closer to the
    // input.
    enum class Wavelets { best, frame, vector };
    Wavelets wavelets = Wavelets::best;
    int dir_bits = 12;
    // Local frames: the along and across values are coded 2^tangent_shift
    // times coarser than the normal one, 0..3 (SPIHT then sends them
    // tangent_shift bit planes later: a vertex moved along the surface
    // moves the surface little).
    int tangent_shift = 2;
    bool scaled = true;          // scale wavelets by sqrt(W_l) (paper Eq. 6)
    int segment_trees = 0;       // trees (base edges) per segment, 1..255 (0: 16, or every tree of a smaller base)
    double layer_ratio = 0;      // what each layer adds, against the one before (0: 2^(1/3))
    bool keep_mesh = false;      // return the fitted mesh in EncodeReport::grid_positions
    int repair_passes = 20;      // most passes that move vertices of flipped faces (0: none)
    // New vertices where the normal through their butterfly prediction
    // meets the surface (normal-mesh placement); false: at their parents'
    // midpoints in the parameter domain.
    bool normal_placement = true;
    int relax_passes = 0;        // passes of relaxation in the parameter domain (0: none)
    // Passes moving the last two levels' vertices across the surface, each
    // towards the input points its triangles pass by (least squares), so
    // that the fitted surface cuts fewer corners (0: none).
    int reach_passes = 2;
    double fit_target_db = 70;   // automatic levels: add levels until the fitted mesh reaches this PSNR
    // Automatic levels: where the finest level has four times the input's
    // faces or more, also code a level fewer over the same base (in the
    // first file's form of the wavelets) and keep the file whose prefixes
    // come closer to the input at 0.5 to 8 bits per input vertex (false:
    // the fit target's levels, and no level more for ceiling_db either).
    bool level_choice = true;
    // Automatic levels, a higher ceiling: where the fitted mesh is below
    // this PSNR at the fit target's levels (which reach the target, not the
    // input's detail), also code one level more over the same base, within
    // the level loop's limits (6 levels, 2^21 faces, 16 times the input's),
    // and keep it where it needs fewer bytes for the same distances to the
    // input, as a larger base must (base_choice). Needs level_choice.
    double ceiling_db = 85;
    // Automatic base: also code bases of twice the faces, up to input faces
    // / 32 (within 64..512), while each needs fewer bytes than the one
    // before for the same distances to the input, on average from the lower
    // head's to the lower best of the two, and keep the last one ahead; a
    // base ahead by under 1 % is kept but ends the doubling (false: the
    // base from the head's budget alone).
    bool base_choice = true;
    // Also code the input itself single-rate with libdraco (edgebreaker,
    // 8 to 16 bits) and report, for each of those files, what the
    // container needs for the same distance to the input
    // (EncodeReport::single_rate): where no prefix of the container comes
    // as close for as few bytes as any of them, a single-rate file serves
    // better, and the container written is only the closest progressive one.
    bool single_rate_check = false;
    // Measure the fit of the file written (EncodeReport::fit_*: its
    // full-rate mesh against the input, 200,000 samples each way; NaN
    // when false). Only the file kept is measured, not every alternative.
    bool measure_fit = true;
    // Crease lines (chains of 8 or more input edges whose faces turn by 30
    // degrees or more, where they hold three quarters of all such edges):
    // kept as base edges that the decoder's prediction does not smooth
    // across (keep), not looked for (ignore), or (best) both coded where
    // the mesh has them and the file kept whose prefixes come closer to the
    // input at 0.5 to 8 bits per input vertex.
    enum class Creases { best, keep, ignore };
    Creases creases = Creases::best;
    // Threads for the work that splits into independent parts (0: one per
    // core the system reports, std::thread::hardware_concurrency()): the
    // two forms of the wavelets, the vertices of a level, the segments'
    // streams, the prefixes measured for the choices, the closest-point
    // queries of the fit and its measurements, and, where the input has
    // creases, the files with and without them. The container is the same,
    // byte for byte, for any count; the simplification, the fitting's
    // passes and the levels' order stay on one thread.
    int threads = 0;
    // Called with a line of progress now and then (nullptr: silent); long
    // stages say how long they have left at their rate so far. With threads,
    // lines may come from any of them, one at a time.
    void (*progress)(void *ctx, const char *line) = nullptr;
    void *progress_ctx = nullptr;
};

struct EncodeReport {
    size_t input_vertices = 0, input_faces = 0;    // after cleaning
    std::string cleaning;                          // what cleaning changed
    size_t base_vertices = 0, base_faces = 0, levels = 0;
    size_t crease_edges = 0;                       // base edges on creases
    size_t vertices = 0, faces = 0;                // semi-regular, level L
    size_t trees = 0, segments = 0, segment_trees = 0, layers = 0, chunks = 0;
    size_t file_bytes = 0, header_bytes = 0, base_bytes = 0, part0_bytes = 0;
    size_t head_bytes = 0;                         // header + base + index part 0
    size_t index_bytes = 0;                        // all index parts
    size_t stream_bytes = 0;                       // all chunks
    std::vector<double> wavelet_energy;            // per level 1..L: sum |w|^2, grid units
    std::vector<size_t> wavelets_nonzero;          // per level 1..L
    std::vector<double> wavelet_tangential;        // per level 1..L: the part of wavelet_energy off the normal of its local frame
    bool frame = false;                            // wavelets in local frames (else vectors)
    size_t tangent_shift = 0;                      // frames: along-surface values this many bits coarser
    double fit_rms = 0, fit_hausdorff = 0;         // surface distance to the input
    double fit_psnr = 0, fit_psnr_hausdorff = 0;   // as PSNR over the bbox diagonal (dB)
    double bbox_diagonal = 0;
    size_t flipped_faces = 0;      // semi-regular faces facing against the input surface
    size_t flipped_base = 0;       // ... against their base face
    size_t degenerate_faces = 0;   // ... of (almost) no area
    // The fitted semi-regular mesh before coding (the above are the
    // full-rate decode, measured at every vertex and 200,000 points a side;
    // these by the fit's measure: RMS over 50,000 points a side by area,
    // Hausdorff distance over those and every vertex).
    double remesh_psnr = 0, remesh_psnr_hausdorff = 0;
    size_t remesh_flipped = 0, remesh_degenerate = 0;
    size_t fit_mapped = 0, fit_unmapped = 0;  // placed through the surface map, or not
    size_t map_clamped = 0;  // input vertices the map clamped into a triangle
    double seconds = 0;
    std::vector<int32_t> grid_positions;           // level-L vertices (keep_mesh only)
    // Prefixes of the file the encoder decoded and measured for its
    // choices: (bytes, RMS surface PSNR to the input, 20,000 points a side
    // uniform by area), in the order measured.
    std::vector<std::pair<size_t, double>> measured_prefixes;
    // single_rate_check: the input coded by libdraco at `bits`, its bytes
    // and RMS surface PSNR to the input, and the bytes the container's
    // prefixes need for that PSNR (0: none of them reaches it).
    struct SingleRate {
        int bits = 0;
        size_t bytes = 0;
        double psnr = 0, container_bytes = 0;
    };
    std::vector<SingleRate> single_rate;
    bool single_rate_better = false;  // every file above closer than the container for its bytes
};

// Encodes a mesh into a container (spec/container.md). The mesh is cleaned
// (srm::clean), simplified to a base mesh, fitted with a semi-regular mesh of
// L levels, and coded. Throws srm::Error for input it cannot handle, and
// bad_option (before any work) for options check_options refuses.
std::vector<uint8_t> encode(const Mesh &input, const EncodeOptions &opts, EncodeReport *report);

// Throws srm::Error (bad_option, naming the option) unless every field of
// `opts` is in its range; cheap, for checks before a mesh is even read.
void check_options(const EncodeOptions &opts);

// The mesh a container decodes to at full rate and level L, as floats: the
// reference the encoder fitted (for tests and measurements).
Mesh decode_full(const std::vector<uint8_t> &container, uint32_t level);

// How faithfully `mesh` follows `reference` (cleaned first): sampled
// symmetric surface distance (RMS and Hausdorff, also as PSNR over the
// reference's bounding-box diagonal), faces of `mesh` facing against the
// reference face nearest their centre, faces of no area, and the topology
// of both.
struct SurfaceComparison {
    double rms = 0, hausdorff = 0, diagonal = 0, psnr_rms = 0, psnr_hausdorff = 0;
    size_t flipped = 0, degenerate = 0;
    long genus = 0, reference_genus = 0;  // -1: not a manifold
    size_t boundary_loops = 0, components = 0, reference_boundary_loops = 0, reference_components = 0;
};
SurfaceComparison compare_surfaces(const Mesh &mesh, const Mesh &reference);

// Where the Hausdorff distance comes from: every vertex a face uses, and
// every face's centroid (the Hausdorff distance often lies inside a face,
// where a flat triangle cuts across a crease or a concavity), of `mesh`
// and of `reference` (cleaned first, as compare_surfaces does), at its
// exact distance to the other's surface; the `count` farthest of each
// kind, farthest first, and how many lie beyond each of `psnr_db`'s
// distances (PSNR over the reference's bounding-box diagonal, as
// SurfaceComparison's). Vertex and face numbers are of `mesh` and of the
// cleaned reference. Throws srm::Error when either mesh has no faces.
struct FarPoint {
    double position[3] = {0, 0, 0};
    double distance = 0, psnr = 0;
    size_t vertex = 0;  // the vertex's number, or the face's for a centroid
};
struct FarPoints {
    struct Side {
        std::vector<FarPoint> far_vertices, far_centres;             // farthest first
        std::vector<size_t> vertices_beyond, centres_beyond;         // per psnr_db entry
        size_t vertices = 0, faces = 0;
    };
    Side reference, mesh;
    double diagonal = 0;
};
FarPoints far_points(const Mesh &mesh, const Mesh &reference, size_t count, const std::vector<double> &psnr_db);

// ---- bytes ------------------------------------------------------------------

// cannot_open / cannot_write with the path on failure. write_file writes a
// temporary beside `path` and renames it, so that a failed write leaves no
// partial file.
std::vector<uint8_t> read_file(const std::string &path);
void write_file(const std::string &path, const std::vector<uint8_t> &bytes);

}  // namespace srm

#endif  // SRMESH_ENCODER_HPP
