// view_args.cpp - see view_args.hpp.
#include "view_args.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cli {

const char kViewHelp[] =
    "view and light (default: uniform weights, a view-independent choice):\n"
    "  --view X,Y,Z         orthographic, direction from the object to the viewer\n"
    "  --camera EX,EY,EZ,TX,TY,TZ   perspective camera at E looking at T\n"
    "  --up X,Y,Z           camera up (default 0,1,0)\n"
    "  --fov DEG            camera vertical field of view (default 45)\n"
    "  --aspect A           camera width / height (default 1)\n"
    "  --light X,Y,Z        direction from the object to a directional light\n"
    "  --mode M             uniform, view (Eq. 19) or light (Eqs. 19 + 20); default:\n"
    "                       light with --light, view with a view, else uniform\n"
    "  --lambda L           weight of the screen-space term (default 0.5)\n"
    "  --material IA,ID,IS,KA,KD,KS,M   Blinn-Phong (default 1,1,1,0.2,0.8,1,10)\n"
    "  --have FILE          index parts and chunks already held (a state file written by --save)\n";

static std::vector<float> floats(const std::string &opt, const std::string &v, size_t n) {
    std::vector<float> out;
    std::stringstream s(v);
    std::string item;
    while (std::getline(s, item, ',')) {
        char *end = nullptr;
        const float f = std::strtof(item.c_str(), &end);
        if (item.empty() || *end || !std::isfinite(f)) throw UsageError(opt + " takes finite numbers (got '" + v + "')");
        out.push_back(f);
    }
    if (out.size() != n) throw UsageError(opt + " takes " + std::to_string(n) + " comma-separated numbers");
    return out;
}

srm_view parse_view(Args &args) {
    srm_view v{};
    const std::string view = args.value("--view", ""), camera = args.value("--camera", "");
    const std::string up = args.value("--up", ""), light = args.value("--light", "");
    const std::string mode = args.value("--mode", ""), material = args.value("--material", "");
    const std::string fov = args.value("--fov", "45"), aspect = args.value("--aspect", "1");
    const std::string lambda = args.value("--lambda", "0.5");
    if (!view.empty() && !camera.empty()) throw UsageError("give --view or --camera, not both");
    v.lambda = floats("--lambda", lambda, 1)[0];
    if (!view.empty()) {
        const std::vector<float> d = floats("--view", view, 3);
        for (int i = 0; i < 3; ++i) v.view[i] = d[i];
    }
    if (!camera.empty()) {
        const std::vector<float> c = floats("--camera", camera, 6);
        v.perspective = 1;
        for (int i = 0; i < 3; ++i) {
            v.eye[i] = c[i];
            v.forward[i] = c[3 + i] - c[i];
        }
        const std::vector<float> u = up.empty() ? std::vector<float>{0, 1, 0} : floats("--up", up, 3);
        for (int i = 0; i < 3; ++i) v.up[i] = u[i];
        v.fov_y = floats("--fov", fov, 1)[0] * 3.14159265f / 180.0f;
        v.aspect = floats("--aspect", aspect, 1)[0];
    }
    if (!light.empty()) {
        const std::vector<float> l = floats("--light", light, 3);
        for (int i = 0; i < 3; ++i) v.light[i] = l[i];
    }
    if (!material.empty()) {
        const std::vector<float> m = floats("--material", material, 7);
        v.material = {m[0], m[1], m[2], m[3], m[4], m[5], m[6]};
    }
    auto nonzero = [](const float *x) { return x[0] != 0 || x[1] != 0 || x[2] != 0; };
    if (!view.empty() && !nonzero(v.view)) throw UsageError("--view must not be the zero vector");
    if (!light.empty() && !nonzero(v.light)) throw UsageError("--light must not be the zero vector");
    if (!camera.empty() && !nonzero(v.forward)) throw UsageError("--camera: the eye and the target coincide");
    const bool has_view = !view.empty() || !camera.empty();
    if (mode.empty()) v.mode = !has_view ? SRM_MODE_UNIFORM : light.empty() ? SRM_MODE_VIEW : SRM_MODE_VIEW_LIGHT;
    else if (mode == "uniform") v.mode = SRM_MODE_UNIFORM;
    else if (mode == "view") v.mode = SRM_MODE_VIEW;
    else if (mode == "light") v.mode = SRM_MODE_VIEW_LIGHT;
    else throw UsageError("--mode takes uniform, view or light (got '" + mode + "')");
    if (v.mode != SRM_MODE_UNIFORM && !has_view) throw UsageError("--mode " + mode + " needs --view or --camera");
    if (v.mode == SRM_MODE_VIEW_LIGHT && light.empty()) throw UsageError("--mode light needs --light");
    return v;
}

// "srmesh-held 2 S P", then S counts: index parts and chunks held per
// segment.
State read_state(const std::string &path, uint32_t num_segments) {
    const std::vector<uint8_t> bytes = srm::read_file(path);
    std::istringstream f(std::string(bytes.begin(), bytes.end()));
    std::string magic;
    int version = 0;
    uint32_t n = 0;
    State st;
    if (!(f >> magic >> version >> n >> st.parts) || magic != "srmesh-held" || version != 2)
        throw srm::Error(path + ": not a state file (it should start with 'srmesh-held 2')", srm::ErrorCode::malformed_file,
                         path);
    if (n != num_segments)
        throw srm::Error(path + ": state for " + std::to_string(n) + " segments, the container has " +
                             std::to_string(num_segments),
                         srm::ErrorCode::malformed_file, path);
    st.held.resize(n);
    for (uint32_t &h : st.held)
        if (!(f >> h)) throw srm::Error(path + ": the state ends early", srm::ErrorCode::malformed_file, path);
    return st;
}

void write_state(const std::string &path, const State &st) {
    std::ostringstream f;
    f << "srmesh-held 2 " << st.held.size() << " " << st.parts << "\n";
    for (size_t k = 0; k < st.held.size(); ++k)
        f << st.held[k] << ((k + 1) % 32 == 0 || k + 1 == st.held.size() ? "\n" : " ");
    const std::string s = f.str();
    srm::write_file(path, std::vector<uint8_t>(s.begin(), s.end()));
}

}  // namespace cli
