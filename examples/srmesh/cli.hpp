// cli.hpp - argument handling shared by the srmesh subcommands.
#ifndef SRMESH_CLI_HPP
#define SRMESH_CLI_HPP

#include <string>
#include <vector>

#include "srmesh_encoder.hpp"

namespace cli {

// Arguments after the subcommand name. Options are "--name value" or
// "--flag"; everything else is positional.
struct Args {
    std::vector<std::string> items;
    size_t next = 0;
    explicit Args(std::vector<std::string> v) : items(std::move(v)) {}
    bool has(const std::string &flag);                 // removes it if present
    std::string value(const std::string &opt, const std::string &fallback);
    long integer(const std::string &opt, long fallback, long lo, long hi);
    double number(const std::string &opt, double fallback, double lo, double hi);
    std::vector<std::string> positional();             // what is left; errors on unknown options
};

struct UsageError : srm::Error {
    explicit UsageError(const std::string &message) : srm::Error(message, srm::ErrorCode::bad_option) {}
};

// Before any long work: throws unless a file can be written at `path`
// (srm::check_writable) and, when `extensions` is given ("obj ply glb"),
// the path ends in one of them.
void check_output(const std::string &path, const char *extensions = nullptr);

double seconds_now();
// Loads a file, or a generated mesh for "--generate NAME".
srm::Mesh input_mesh(Args &args, std::string *label);

int cmd_draco(Args args);
int cmd_encode(Args args);
int cmd_decode(Args args);
int cmd_info(Args args);
int cmd_select(Args args);
int cmd_render(Args args);

}  // namespace cli

#endif
