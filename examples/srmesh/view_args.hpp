// view_args.hpp - the options that describe a view, a light and what is
// held, shared by "srmesh select" and "srmesh decode".
#ifndef SRMESH_VIEW_ARGS_HPP
#define SRMESH_VIEW_ARGS_HPP

#include <string>
#include <vector>

#include "cli.hpp"
#include "srmesh.h"

namespace cli {

extern const char kViewHelp[];

// Reads --mode, --view, --camera, --up, --fov, --aspect, --light, --lambda,
// --material. Throws UsageError with the reason when they do not make a view.
srm_view parse_view(Args &args);

// What a client holds: index parts, and chunks per segment.
struct State {
    uint32_t parts = 1;
    std::vector<uint32_t> held;
};
State read_state(const std::string &path, uint32_t num_segments);
void write_state(const std::string &path, const State &st);

}  // namespace cli

#endif
