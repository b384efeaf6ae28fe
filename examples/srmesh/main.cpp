// main.cpp - the srmesh command: dispatch to subcommands.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"

namespace cli {

bool Args::has(const std::string &flag) {
    for (size_t i = 0; i < items.size(); ++i)
        if (items[i] == flag) {
            items.erase(items.begin() + static_cast<long>(i));
            return true;
        }
    return false;
}

std::string Args::value(const std::string &opt, const std::string &fallback) {
    for (size_t i = 0; i < items.size(); ++i)
        if (items[i] == opt) {
            if (i + 1 >= items.size()) throw UsageError(opt + " needs a value");
            std::string v = items[i + 1];
            items.erase(items.begin() + static_cast<long>(i), items.begin() + static_cast<long>(i) + 2);
            return v;
        }
    return fallback;
}

long Args::integer(const std::string &opt, long fallback, long lo, long hi) {
    const std::string v = value(opt, "");
    if (v.empty()) return fallback;
    char *end = nullptr;
    const long x = std::strtol(v.c_str(), &end, 10);
    if (*end || x < lo || x > hi)
        throw UsageError(opt + " must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got '" + v + "')");
    return x;
}

double Args::number(const std::string &opt, double fallback, double lo, double hi) {
    const std::string v = value(opt, "");
    if (v.empty()) return fallback;
    char *end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (*end || !(x >= lo && x <= hi))
        throw UsageError(opt + " must be a number in " + std::to_string(lo) + ".." + std::to_string(hi) + " (got '" + v + "')");
    return x;
}

std::vector<std::string> Args::positional() {
    for (const std::string &s : items)
        if (s.size() > 1 && s[0] == '-') throw UsageError("unknown option '" + s + "'");
    return items;
}

double seconds_now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void check_output(const std::string &path, const char *extensions) {
    if (extensions) {
        const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
        std::string ext = dot == std::string::npos || (slash != std::string::npos && dot < slash) ? "" : path.substr(dot + 1);
        for (char &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        std::string list, word;
        bool known = false;
        for (const char *p = extensions;; ++p) {
            if (*p && *p != ' ') {
                word += *p;
                continue;
            }
            if (!word.empty()) {
                known = known || word == ext;
                list += (list.empty() ? "." : ", .") + word;
                word.clear();
            }
            if (!*p) break;
        }
        if (!known)
            throw srm::Error("cannot write '" + path + "': the name must end in " + list, srm::ErrorCode::unsupported_format,
                             path);
    }
    srm::check_writable(path);
}

srm::Mesh input_mesh(Args &args, std::string *label) {
    const std::string gen = args.value("--generate", "");
    if (!gen.empty()) {
        *label = "generated " + gen;
        if (gen == "torus") return srm::make_torus(48, 24, 1.0f, 0.35f);
        if (gen == "icosphere") return srm::make_icosphere(3);
        if (gen == "random") return srm::make_random_mesh(2000, 4000, 1);
        if (gen == "bumpy") return srm::make_bumpy_sphere(5, 0.15f);
        if (gen == "field") return srm::make_height_field(64);
        if (gen == "box") return srm::make_box(32, 0.15f);
        // A large input, for timings: 500,000 vertices, 1,000,000 faces.
        if (gen == "torus-1m") return srm::make_torus(1000, 500, 1.0f, 0.35f);
        throw UsageError("--generate takes torus, icosphere, bumpy, field, box, random or torus-1m (got '" + gen + "')");
    }
    std::vector<std::string> pos = args.positional();
    if (pos.size() != 1) throw UsageError("give one input mesh file, or --generate NAME");
    *label = pos[0];
    return srm::load_mesh(pos[0]);
}

}  // namespace cli

static void usage(std::FILE *f) {
    std::fprintf(f,
                 "usage: srmesh COMMAND [options]\n"
                 "\n"
                 "commands:\n"
                 "  encode   turn a mesh into an srmesh container\n"
                 "  info     what a container holds\n"
                 "  select   the byte ranges to fetch next for a view, a light and a budget\n"
                 "  decode   rebuild the mesh from a container, or from what a budget buys\n"
                 "  render   a PNG of a mesh, or of what a budget buys for a view and a light\n"
                 "  draco    code a mesh as the srmesh Draco base-mesh profile with libdraco,\n"
                 "           decode it with the C99 decoder and with libdraco, compare\n"
                 "\n"
                 "'srmesh COMMAND --help' describes a command.\n");
}

int main(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const std::string cmd = argv[1];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        usage(stdout);
        return 0;
    }
    cli::Args args(std::vector<std::string>(argv + 2, argv + argc));
    try {
        if (cmd == "draco") return cli::cmd_draco(args);
        if (cmd == "encode") return cli::cmd_encode(args);
        if (cmd == "decode") return cli::cmd_decode(args);
        if (cmd == "info") return cli::cmd_info(args);
        if (cmd == "select") return cli::cmd_select(args);
        if (cmd == "render") return cli::cmd_render(args);
        std::fprintf(stderr, "srmesh: unknown command '%s'\n\n", cmd.c_str());
        usage(stderr);
        return 2;
    } catch (const cli::UsageError &e) {
        std::fprintf(stderr, "srmesh %s: %s (see 'srmesh %s --help')\n", cmd.c_str(), e.what(), cmd.c_str());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "srmesh %s: %s\n", cmd.c_str(), e.what());
        return 1;
    }
}
