// cmd_select.cpp - "srmesh select": which byte ranges to fetch next.
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "session.hpp"
#include "view_args.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh select FILE.srm --budget BYTES [view options] [--json] [--save FILE]\n"
    "\n"
    "Chooses the chunks that lower the perceived distortion most for a view and\n"
    "a light within BYTES more bytes (head excluded), from the index alone,\n"
    "starting from what is already held (--have). The index parts it needs on\n"
    "the way are fetched first and count in the budget. Prints the byte ranges\n"
    "to fetch, adjacent ranges merged, and the state after; then, for the bytes\n"
    "left, the start of one more chunk, which a front-to-back feed decodes (a\n"
    "stream's prefix does) but which is not held, so not in the state saved.\n"
    "\n"
    "options:\n"
    "  --budget BYTES       bytes of chunks to fetch now (required)\n"
    "  --json               print JSON instead of text\n"
    "  --save FILE          write the state after the fetch (index parts, chunks per segment)\n"
    "\n";

int cmd_select(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        std::fputs(kViewHelp, stdout);
        return 0;
    }
    const std::string budget_s = args.value("--budget", "");
    const std::string have = args.value("--have", ""), save = args.value("--save", "");
    const bool json = args.has("--json");
    const srm_view view = parse_view(args);
    std::vector<std::string> pos = args.positional();
    if (pos.size() != 1) throw UsageError("give one container file");
    if (budget_s.empty()) throw UsageError("give --budget BYTES");
    char *end = nullptr;
    const unsigned long long budget = std::strtoull(budget_s.c_str(), &end, 10);
    if (*end || budget_s[0] == '-') throw UsageError("--budget takes a byte count, not '" + budget_s + "'");
    if (!save.empty()) check_output(save);
    Session s(pos[0], 0);  // level 0: selection needs the index, not the fine mesh
    const srm_info &info = s.info();
    if (!have.empty()) {
        const State st = read_state(have, info.num_segments);
        s.feed_state(st.parts, st.held);
    }
    const std::vector<uint32_t> before = s.held();
    const Session::Choice c = s.choose(budget, view);
    uint32_t segs = 0, chunks = 0, total = 0;
    for (uint32_t k = 0; k < info.num_segments; ++k) {
        segs += c.target[k] > before[k];
        chunks += c.target[k] - before[k];
        total += c.target[k];
    }
    static const char *modes[] = {"uniform", "view", "light"};
    if (json) {
        std::printf("{\"file\": \"%s\", \"mode\": \"%s\", \"budget\": %llu, \"bytes\": %llu, \"head\": %llu,\n",
                    pos[0].c_str(), modes[view.mode], budget, (unsigned long long)c.bytes,
                    (unsigned long long)info.head_size);
        std::printf(" \"parts\": [");
        for (size_t i = 0; i < c.parts.size(); ++i)
            std::printf("%s[%llu, %llu]", i ? ", " : "", (unsigned long long)c.parts[i].offset,
                        (unsigned long long)c.parts[i].size);
        std::printf("],\n \"ranges\": [");
        for (size_t i = 0; i < c.ranges.size(); ++i)
            std::printf("%s[%llu, %llu]", i ? ", " : "", (unsigned long long)c.ranges[i].offset,
                        (unsigned long long)c.ranges[i].size);
        std::printf("],\n \"tail\": [%llu, %llu]", (unsigned long long)c.tail.offset, (unsigned long long)c.tail.size);
        std::printf(",\n \"index_parts\": %u, \"held\": [", s.parts_held());
        for (uint32_t k = 0; k < info.num_segments; ++k) std::printf("%s%u", k ? ", " : "", c.target[k]);
        std::printf("]}\n");
    } else {
        std::printf("# mode %s, budget %llu bytes: %zu index parts and %zu chunk ranges, %llu bytes, "
                    "%u chunks of %u segments\n",
                    modes[view.mode], budget, c.parts.size(), c.ranges.size(), (unsigned long long)c.bytes, chunks,
                    segs);
        std::printf("# offset size\n");
        for (const srm_range &r : c.parts)
            std::printf("%llu %llu index part\n", (unsigned long long)r.offset, (unsigned long long)r.size);
        for (const srm_range &r : c.ranges)
            std::printf("%llu %llu\n", (unsigned long long)r.offset, (unsigned long long)r.size);
        if (c.tail.size)
            std::printf("%llu %llu start of a chunk, for a front-to-back feed (not in the state saved)\n",
                        (unsigned long long)c.tail.offset, (unsigned long long)c.tail.size);
        std::printf("# after: %u index parts of %u, %u chunks held\n", s.parts_held(), info.layers, total);
        // The model distortion of the result under every model the options
        // describe (a view-independent choice can be judged for a view too).
        std::printf("# model distortion after (sum F_s G_s):");
        for (int m = 0; m <= 2; ++m) {
            srm_view vm = view;
            vm.mode = srm_mode(m);
            try {
                std::printf(" %s %.4g", modes[m], s.model_distortion(c.target, vm));
            } catch (const srm::Error &) {
                break;  // no view or no light given for this model
            }
        }
        std::printf("\n");
    }
    if (!save.empty()) write_state(save, State{s.parts_held(), c.target});
    return 0;
}

}  // namespace cli
