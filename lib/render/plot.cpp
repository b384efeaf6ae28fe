// plot.cpp - line plots and contact sheets of srmesh_render.hpp.
#include "../srmesh_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "../srmesh_encoder.hpp"

namespace srm {

namespace {

// 5x7 glyphs for ' ' (32) to '~' (126): five columns left to right, bit 0
// the top row, in the manner of character LCD controllers.
const uint8_t kFont[95][5] = {
    {0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x5F, 0x00, 0x00}, {0x00, 0x07, 0x00, 0x07, 0x00},
    {0x14, 0x7F, 0x14, 0x7F, 0x14}, {0x24, 0x2A, 0x7F, 0x2A, 0x12}, {0x23, 0x13, 0x08, 0x64, 0x62},
    {0x36, 0x49, 0x55, 0x22, 0x50}, {0x00, 0x05, 0x03, 0x00, 0x00}, {0x00, 0x1C, 0x22, 0x41, 0x00},
    {0x00, 0x41, 0x22, 0x1C, 0x00}, {0x14, 0x08, 0x3E, 0x08, 0x14}, {0x08, 0x08, 0x3E, 0x08, 0x08},
    {0x00, 0x50, 0x30, 0x00, 0x00}, {0x08, 0x08, 0x08, 0x08, 0x08}, {0x00, 0x60, 0x60, 0x00, 0x00},
    {0x20, 0x10, 0x08, 0x04, 0x02},
    // 0-9
    {0x3E, 0x51, 0x49, 0x45, 0x3E}, {0x00, 0x42, 0x7F, 0x40, 0x00}, {0x42, 0x61, 0x51, 0x49, 0x46},
    {0x21, 0x41, 0x45, 0x4B, 0x31}, {0x18, 0x14, 0x12, 0x7F, 0x10}, {0x27, 0x45, 0x45, 0x45, 0x39},
    {0x3C, 0x4A, 0x49, 0x49, 0x30}, {0x01, 0x71, 0x09, 0x05, 0x03}, {0x36, 0x49, 0x49, 0x49, 0x36},
    {0x06, 0x49, 0x49, 0x29, 0x1E},
    // : ; < = > ? @
    {0x00, 0x36, 0x36, 0x00, 0x00}, {0x00, 0x56, 0x36, 0x00, 0x00}, {0x08, 0x14, 0x22, 0x41, 0x00},
    {0x14, 0x14, 0x14, 0x14, 0x14}, {0x00, 0x41, 0x22, 0x14, 0x08}, {0x02, 0x01, 0x51, 0x09, 0x06},
    {0x32, 0x49, 0x79, 0x41, 0x3E},
    // A-Z
    {0x7E, 0x11, 0x11, 0x11, 0x7E}, {0x7F, 0x49, 0x49, 0x49, 0x36}, {0x3E, 0x41, 0x41, 0x41, 0x22},
    {0x7F, 0x41, 0x41, 0x22, 0x1C}, {0x7F, 0x49, 0x49, 0x49, 0x41}, {0x7F, 0x09, 0x09, 0x09, 0x01},
    {0x3E, 0x41, 0x49, 0x49, 0x7A}, {0x7F, 0x08, 0x08, 0x08, 0x7F}, {0x00, 0x41, 0x7F, 0x41, 0x00},
    {0x20, 0x40, 0x41, 0x3F, 0x01}, {0x7F, 0x08, 0x14, 0x22, 0x41}, {0x7F, 0x40, 0x40, 0x40, 0x40},
    {0x7F, 0x02, 0x0C, 0x02, 0x7F}, {0x7F, 0x04, 0x08, 0x10, 0x7F}, {0x3E, 0x41, 0x41, 0x41, 0x3E},
    {0x7F, 0x09, 0x09, 0x09, 0x06}, {0x3E, 0x41, 0x51, 0x21, 0x5E}, {0x7F, 0x09, 0x19, 0x29, 0x46},
    {0x46, 0x49, 0x49, 0x49, 0x31}, {0x01, 0x01, 0x7F, 0x01, 0x01}, {0x3F, 0x40, 0x40, 0x40, 0x3F},
    {0x1F, 0x20, 0x40, 0x20, 0x1F}, {0x3F, 0x40, 0x38, 0x40, 0x3F}, {0x63, 0x14, 0x08, 0x14, 0x63},
    {0x07, 0x08, 0x70, 0x08, 0x07}, {0x61, 0x51, 0x49, 0x45, 0x43},
    // [ \ ] ^ _ `
    {0x00, 0x7F, 0x41, 0x41, 0x00}, {0x02, 0x04, 0x08, 0x10, 0x20}, {0x00, 0x41, 0x41, 0x7F, 0x00},
    {0x04, 0x02, 0x01, 0x02, 0x04}, {0x40, 0x40, 0x40, 0x40, 0x40}, {0x00, 0x01, 0x02, 0x04, 0x00},
    // a-z
    {0x20, 0x54, 0x54, 0x54, 0x78}, {0x7F, 0x48, 0x44, 0x44, 0x38}, {0x38, 0x44, 0x44, 0x44, 0x20},
    {0x38, 0x44, 0x44, 0x48, 0x7F}, {0x38, 0x54, 0x54, 0x54, 0x18}, {0x08, 0x7E, 0x09, 0x01, 0x02},
    {0x0C, 0x52, 0x52, 0x52, 0x3E}, {0x7F, 0x08, 0x04, 0x04, 0x78}, {0x00, 0x44, 0x7D, 0x40, 0x00},
    {0x20, 0x40, 0x44, 0x3D, 0x00}, {0x7F, 0x10, 0x28, 0x44, 0x00}, {0x00, 0x41, 0x7F, 0x40, 0x00},
    {0x7C, 0x04, 0x18, 0x04, 0x78}, {0x7C, 0x08, 0x04, 0x04, 0x78}, {0x38, 0x44, 0x44, 0x44, 0x38},
    {0x7C, 0x14, 0x14, 0x14, 0x08}, {0x08, 0x14, 0x14, 0x18, 0x7C}, {0x7C, 0x08, 0x04, 0x04, 0x08},
    {0x48, 0x54, 0x54, 0x54, 0x20}, {0x04, 0x3F, 0x44, 0x40, 0x20}, {0x3C, 0x40, 0x40, 0x20, 0x7C},
    {0x1C, 0x20, 0x40, 0x20, 0x1C}, {0x3C, 0x40, 0x30, 0x40, 0x3C}, {0x44, 0x28, 0x10, 0x28, 0x44},
    {0x0C, 0x50, 0x50, 0x50, 0x3C}, {0x44, 0x64, 0x54, 0x4C, 0x44},
    // { | } ~
    {0x00, 0x08, 0x36, 0x41, 0x00}, {0x00, 0x00, 0x7F, 0x00, 0x00}, {0x00, 0x41, 0x36, 0x08, 0x00},
    {0x08, 0x04, 0x08, 0x10, 0x08},
};

struct Rgb {
    uint8_t r, g, b;
};

// Distinct on screen and apart in lightness, so that grey prints still
// tell most of them apart (markers do the rest).
const Rgb kPalette[] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44},   {255, 127, 14}, {148, 103, 189},
                        {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
const int kPaletteSize = int(sizeof kPalette / sizeof kPalette[0]);

struct Canvas {
    Image &img;
    int clip_x0 = 0, clip_y0 = 0, clip_x1 = 0, clip_y1 = 0;  // inclusive
    explicit Canvas(Image &i) : img(i), clip_x1(i.width - 1), clip_y1(i.height - 1) {}
    void set(int x, int y, Rgb c) {
        if (x < clip_x0 || x > clip_x1 || y < clip_y0 || y > clip_y1) return;
        uint8_t *p = img.at(x, y);
        if (img.channels == 1) {
            p[0] = c.r;
        } else {
            p[0] = c.r;
            p[1] = c.g;
            p[2] = c.b;
        }
    }
    void fill(int x0, int y0, int x1, int y1, Rgb c) {  // inclusive corners
        for (int y = std::max(y0, clip_y0); y <= std::min(y1, clip_y1); ++y)
            for (int x = std::max(x0, clip_x0); x <= std::min(x1, clip_x1); ++x) set(x, y, c);
    }
    void hline(int x0, int x1, int y, Rgb c) { fill(std::min(x0, x1), y, std::max(x0, x1), y, c); }
    void vline(int x, int y0, int y1, Rgb c) { fill(x, std::min(y0, y1), x, std::max(y0, y1), c); }
    void rect(int x0, int y0, int x1, int y1, Rgb c) {
        hline(x0, x1, y0, c);
        hline(x0, x1, y1, c);
        vline(x0, y0, y1, c);
        vline(x1, y0, y1, c);
    }
    // A square brush of `w` pixels along a Bresenham line.
    void line(int x0, int y0, int x1, int y1, int w, Rgb c) {
        const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
        int err = dx + dy;
        const int lo = -(w - 1) / 2, hi = w / 2;
        for (;;) {
            fill(x0 + lo, y0 + lo, x0 + hi, y0 + hi, c);
            if (x0 == x1 && y0 == y1) break;
            const int e2 = 2 * err;
            if (e2 >= dy) {
                err += dy;
                x0 += sx;
            }
            if (e2 <= dx) {
                err += dx;
                y0 += sy;
            }
        }
    }
    void marker(int shape, int x, int y, int r, Rgb c) {
        for (int j = -r; j <= r; ++j)
            for (int i = -r; i <= r; ++i) {
                bool on = false;
                switch (shape % 6) {
                case 0: on = i * i + j * j <= r * r + r; break;                     // disc
                case 1: on = std::abs(i) < r && std::abs(j) < r; break;             // square
                case 2: on = 2 * std::abs(i) <= j + r; break;                       // triangle
                case 3: on = std::abs(i) + std::abs(j) <= r; break;                 // diamond
                case 4: on = std::abs(i - j) <= 1 || std::abs(i + j) <= 1; break;   // cross
                default: on = std::abs(i) <= 1 || std::abs(j) <= 1; break;          // plus
                }
                if (on) set(x + i, y + j, c);
            }
    }
};

const Rgb kBlack{0, 0, 0}, kWhite{255, 255, 255}, kGrid{228, 228, 228}, kFrame{60, 60, 60};

void text(Canvas &cv, int x, int y, const std::string &s, int scale, Rgb c, bool upward) {
    for (size_t i = 0; i < s.size(); ++i) {
        const unsigned char ch = static_cast<unsigned char>(s[i]);
        const uint8_t *g = kFont[(ch >= 32 && ch <= 126 ? ch : '?') - 32];
        for (int col = 0; col < 5; ++col)
            for (int row = 0; row < 7; ++row) {
                if (!((g[col] >> row) & 1)) continue;
                const int along = int(i) * 6 + col;
                if (upward)
                    cv.fill(x + row * scale, y - (along + 1) * scale, x + (row + 1) * scale - 1, y - along * scale - 1, c);
                else
                    cv.fill(x + along * scale, y + row * scale, x + (along + 1) * scale - 1, y + (row + 1) * scale - 1, c);
            }
    }
}

// Ticks of an axis: positions in data units and their labels.
struct Ticks {
    double lo = 0, hi = 1;  // the axis range (log10 of it on a log axis)
    std::vector<double> major, minor;  // in axis units (log10 on a log axis)
    std::vector<std::string> labels;
};

std::string number(double v, int decimals) {
    char buf[64];
    if (v == 0) v = 0;  // no "-0"
    const double a = std::abs(v);
    if (a != 0 && (a >= 1e7 || a < 1e-4)) std::snprintf(buf, sizeof buf, "%.3g", v);
    else std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), v);
    return buf;
}

double nice_step(double span, int target) {
    const double raw = span / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double f = raw / mag;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

Ticks linear_ticks(double lo, double hi, bool auto_lo, bool auto_hi, int target) {
    Ticks t;
    if (!(hi > lo)) {  // one value: a unit around it
        const double pad = lo != 0 ? std::abs(lo) * 0.1 : 1;
        lo -= pad;
        hi += pad;
    }
    const double step = nice_step(hi - lo, target);
    if (auto_lo) lo = std::floor(lo / step + 1e-9) * step;
    if (auto_hi) hi = std::ceil(hi / step - 1e-9) * step;
    t.lo = lo;
    t.hi = hi;
    const int decimals = int(-std::floor(std::log10(step) + 1e-9));
    // (The count bound only matters for ranges too wide or narrow for doubles.)
    for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9 && t.major.size() < 64; k += 1) {
        t.major.push_back(k * step);
        t.labels.push_back(number(k * step, decimals));
    }
    return t;
}

Ticks log_ticks(double lo, double hi, bool auto_lo, bool auto_hi) {
    Ticks t;
    double a = std::log10(lo), b = std::log10(hi);
    if (!(b > a)) {
        a -= 0.5;
        b += 0.5;
    }
    if (auto_lo) a = std::floor(a + 1e-9);
    if (auto_hi) b = std::ceil(b - 1e-9);
    t.lo = a;
    t.hi = b;
    const bool dense = b - a <= 2.01;  // few decades: label 2 and 5 as well
    for (double d = std::floor(a); d <= std::ceil(b); d += 1)
        for (int m = 1; m <= 9; ++m) {
            const double v = std::log10(m) + d;
            if (v < a - 1e-9 || v > b + 1e-9) continue;
            const double value = m * std::pow(10.0, d);
            if (m == 1 || (dense && (m == 2 || m == 5))) {
                t.major.push_back(v);
                t.labels.push_back(number(value, int(std::max(0.0, -d))));
            } else {
                t.minor.push_back(v);
            }
        }
    return t;
}

bool usable(double x, double y, bool log_x) { return std::isfinite(x) && std::isfinite(y) && (!log_x || x > 0); }

// Liang-Barsky clipping of a segment to [x0, x1] x [y0, y1].
bool clip_segment(double &ax, double &ay, double &bx, double &by, double x0, double y0, double x1, double y1) {
    double t0 = 0, t1 = 1;
    const double dx = bx - ax, dy = by - ay;
    const double p[4] = {-dx, dx, -dy, dy}, q[4] = {ax - x0, x1 - ax, ay - y0, y1 - ay};
    for (int i = 0; i < 4; ++i) {
        if (p[i] == 0) {
            if (q[i] < 0) return false;
        } else {
            const double r = q[i] / p[i];
            if (p[i] < 0) t0 = std::max(t0, r);
            else t1 = std::min(t1, r);
        }
    }
    if (t0 > t1) return false;
    const double cx = ax, cy = ay;
    ax = cx + t0 * dx;
    ay = cy + t0 * dy;
    bx = cx + t1 * dx;
    by = cy + t1 * dy;
    return true;
}

}  // namespace

int text_width(const std::string &s, int scale) { return int(s.size()) * 6 * scale; }

void draw_text(Image &img, int x, int y, const std::string &s, int scale, const uint8_t rgb[3], bool upward) {
    Canvas cv(img);
    text(cv, x, y, s, std::max(1, scale), {rgb[0], rgb[1], rgb[2]}, upward);
}

Image plot(const std::vector<Series> &series, const PlotOptions &opt) {
    if (opt.width < 200 || opt.width > 8192 || opt.height < 200 || opt.height > 8192)
        throw Error("plot: the size must be 200..8192 pixels each way");
    if (opt.font_scale < 1 || opt.font_scale > 4) throw Error("plot: font_scale must be 1..4");
    if (opt.line_width < 1 || opt.line_width > 8) throw Error("plot: line_width must be 1..8");
    for (const Series &s : series)
        if (s.x.size() != s.y.size()) throw Error("plot: series '" + s.name + "' has x and y of different lengths");
    const bool lx = opt.log_x;
    // Data ranges.
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (const Series &s : series)
        for (size_t i = 0; i < s.x.size(); ++i)
            if (usable(s.x[i], s.y[i], lx)) {
                xmin = std::min(xmin, s.x[i]);
                xmax = std::max(xmax, s.x[i]);
                ymin = std::min(ymin, s.y[i]);
                ymax = std::max(ymax, s.y[i]);
            }
    if (!(xmin <= xmax)) {
        xmin = lx ? 1 : 0;
        xmax = lx ? 10 : 1;
        ymin = 0;
        ymax = 1;
    }
    const bool ax_lo = std::isnan(opt.x_min), ax_hi = std::isnan(opt.x_max);
    const bool ay_lo = std::isnan(opt.y_min), ay_hi = std::isnan(opt.y_max);
    if (!ax_lo) xmin = opt.x_min;
    if (!ax_hi) xmax = opt.x_max;
    if (!ay_lo) ymin = opt.y_min;
    if (!ay_hi) ymax = opt.y_max;
    if ((!ax_lo && !ax_hi && !(opt.x_min < opt.x_max)) || (!ay_lo && !ay_hi && !(opt.y_min < opt.y_max)))
        throw Error("plot: an axis minimum must be below its maximum");
    if (lx && !(xmin > 0 && xmax > 0)) throw Error("plot: a log axis needs a positive range");
    if (!std::isfinite(xmin) || !std::isfinite(xmax) || !std::isfinite(ymin) || !std::isfinite(ymax))
        throw Error("plot: axis limits must be finite");

    const int s = opt.font_scale, ch = 6 * s, line_h = 8 * s, pad = 4 * s;
    const Ticks yt = linear_ticks(ymin, ymax, ay_lo, ay_hi, std::max(3, opt.height / (12 * line_h) + 3));
    // Layout: the x tick count depends on the plot width, which depends on
    // the y labels' width only.
    int ylabel_w = 0;
    for (const std::string &l : yt.labels) ylabel_w = std::max(ylabel_w, text_width(l, s));
    const int left = pad + (opt.y_label.empty() ? 0 : line_h + pad) + ylabel_w + pad + 2 * s;
    const int right = opt.width - 1 - 3 * ch;
    const int top = pad + (opt.title.empty() ? 0 : line_h + 2 * pad) + s;
    const int bottom = opt.height - 1 - (pad + line_h + pad + (opt.x_label.empty() ? 0 : line_h + pad) + s);
    if (right - left < 40 || bottom - top < 40) throw Error("plot: too small for its labels");
    const Ticks xt = lx ? log_ticks(xmin, xmax, ax_lo, ax_hi)
                        : linear_ticks(xmin, xmax, ax_lo, ax_hi, std::max(2, (right - left) / (10 * ch)));

    Image img(opt.width, opt.height, 3, 255);
    Canvas cv(img);
    auto px = [&](double x) { return left + (x - xt.lo) / (xt.hi - xt.lo) * (right - left); };
    auto py = [&](double y) { return bottom - (y - yt.lo) / (yt.hi - yt.lo) * (bottom - top); };
    auto axis_x = [&](double x) { return lx ? std::log10(x) : x; };

    // Grid, ticks and their labels.
    for (size_t i = 0; i < xt.major.size(); ++i) {
        const int x = int(std::lround(px(xt.major[i])));
        if (opt.grid) cv.vline(x, top, bottom, kGrid);
        cv.vline(x, bottom, bottom + 2 * s, kBlack);
        const int w = text_width(xt.labels[i], s) - s;
        text(cv, x - w / 2, bottom + 2 * s + pad, xt.labels[i], s, kBlack, false);
    }
    for (double v : xt.minor) cv.vline(int(std::lround(px(v))), bottom, bottom + s, kBlack);
    for (size_t i = 0; i < yt.major.size(); ++i) {
        const int y = int(std::lround(py(yt.major[i])));
        if (opt.grid) cv.hline(left, right, y, kGrid);
        cv.hline(left - 2 * s, left, y, kBlack);
        const int w = text_width(yt.labels[i], s) - s;
        text(cv, left - 2 * s - pad - w, y - 7 * s / 2, yt.labels[i], s, kBlack, false);
    }
    cv.rect(left, top, right, bottom, kFrame);
    if (!opt.title.empty())
        text(cv, (opt.width - text_width(opt.title, s)) / 2, pad, opt.title, s, kBlack, false);
    if (!opt.x_label.empty())
        text(cv, (left + right - text_width(opt.x_label, s)) / 2, bottom + 2 * s + pad + line_h + pad, opt.x_label, s,
             kBlack, false);
    if (!opt.y_label.empty())
        text(cv, pad, (top + bottom + text_width(opt.y_label, s)) / 2, opt.y_label, s, kBlack, true);

    // The series, clipped to the plot area.
    cv.clip_x0 = left + 1;
    cv.clip_y0 = top + 1;
    cv.clip_x1 = right - 1;
    cv.clip_y1 = bottom - 1;
    const double cx0 = left - 4.0 * (right - left), cx1 = right + 4.0 * (right - left);
    const double cy0 = top - 4.0 * (bottom - top), cy1 = bottom + 4.0 * (bottom - top);
    for (size_t k = 0; k < series.size(); ++k) {
        const Series &se = series[k];
        const Rgb c = kPalette[k % kPaletteSize];
        bool have_prev = false;
        double qx = 0, qy = 0;
        for (size_t i = 0; i < se.x.size(); ++i) {
            if (!usable(se.x[i], se.y[i], lx)) {
                have_prev = false;
                continue;
            }
            const double x = px(axis_x(se.x[i])), y = py(se.y[i]);
            if (have_prev) {
                double ax = qx, ay = qy, bx = x, by = y;
                if (clip_segment(ax, ay, bx, by, cx0, cy0, cx1, cy1))
                    cv.line(int(std::lround(ax)), int(std::lround(ay)), int(std::lround(bx)), int(std::lround(by)),
                            opt.line_width, c);
            }
            qx = x;
            qy = y;
            have_prev = true;
        }
        if (opt.markers)
            for (size_t i = 0; i < se.x.size(); ++i) {
                if (!usable(se.x[i], se.y[i], lx)) continue;
                const double x = px(axis_x(se.x[i])), y = py(se.y[i]);
                if (x < cx0 || x > cx1 || y < cy0 || y > cy1) continue;
                cv.marker(int(k), int(std::lround(x)), int(std::lround(y)), 2 * s + 1, c);
            }
    }

    // Legend: in the corner of the plot area with the fewest data points.
    size_t named = 0;
    int name_w = 0;
    for (const Series &se : series)
        if (!se.name.empty()) {
            ++named;
            name_w = std::max(name_w, text_width(se.name, s));
        }
    if (named) {
        const int sample = 5 * ch, row_h = line_h + pad;
        const int w = pad + sample + pad + name_w + pad, h = pad + int(named) * row_h;
        const int inset = 3 * s;
        const int xs[2] = {right - inset - w, left + inset}, ys[2] = {top + inset, bottom - inset - h};
        // Points and lines under each candidate, the lines sampled along
        // their length, the box widened by a marker.
        int best = 0;
        size_t best_count = SIZE_MAX;
        const int reach = 3 * s;
        for (int corner = 0; corner < 4; ++corner) {  // top-right, top-left, bottom-right, bottom-left
            const int x0 = xs[corner & 1] - reach, y0 = ys[corner >> 1] - reach;
            const int x1 = x0 + w + 2 * reach, y1 = y0 + h + 2 * reach;
            auto inside = [&](double x, double y) { return x >= x0 && x <= x1 && y >= y0 && y <= y1; };
            size_t count = 0;
            for (const Series &se : series) {
                bool have_prev = false;
                double qx = 0, qy = 0;
                for (size_t i = 0; i < se.x.size(); ++i) {
                    if (!usable(se.x[i], se.y[i], lx)) {
                        have_prev = false;
                        continue;
                    }
                    const double x = px(axis_x(se.x[i])), y = py(se.y[i]);
                    count += 8 * inside(x, y);
                    if (have_prev)
                        for (int j = 1; j < 32; ++j) count += inside(qx + (x - qx) * j / 32, qy + (y - qy) * j / 32);
                    qx = x;
                    qy = y;
                    have_prev = true;
                }
            }
            if (count < best_count) {
                best_count = count;
                best = corner;
            }
        }
        const int x0 = xs[best & 1], y0 = ys[best >> 1];
        cv.fill(x0, y0, x0 + w, y0 + h, kWhite);
        cv.rect(x0, y0, x0 + w, y0 + h, kFrame);
        int row = 0;
        for (size_t k = 0; k < series.size(); ++k) {
            if (series[k].name.empty()) continue;
            const Rgb c = kPalette[k % kPaletteSize];
            const int y = y0 + pad + row * row_h + line_h / 2 - s;
            cv.line(x0 + pad, y, x0 + pad + sample, y, opt.line_width, c);
            if (opt.markers) cv.marker(int(k), x0 + pad + sample / 2, y, 2 * s + 1, c);
            text(cv, x0 + pad + sample + pad, y0 + pad + row * row_h, series[k].name, s, kBlack, false);
            ++row;
        }
    }
    return img;
}

Image contact_sheet(const std::vector<Image> &images, const std::vector<std::string> &captions,
                    const SheetOptions &opt) {
    if (images.empty()) throw Error("contact_sheet: no images");
    if (opt.caption_scale < 1 || opt.caption_scale > 4) throw Error("contact_sheet: caption_scale must be 1..4");
    if (opt.gap < 0 || opt.gap > 1000) throw Error("contact_sheet: gap must be 0..1000");
    const int n = int(images.size());
    const int cols = opt.columns > 0 ? std::min(opt.columns, n) : n, rows = (n + cols - 1) / cols;
    const int s = opt.caption_scale;
    auto lines_of = [](const std::string &c) {
        std::vector<std::string> out;
        size_t at = 0;
        while (at <= c.size()) {
            const size_t nl = std::min(c.find('\n', at), c.size());
            out.push_back(c.substr(at, nl - at));
            at = nl + 1;
        }
        return out;
    };
    int cell_w = 0, cell_h = 0, caption_lines = 0;
    for (int i = 0; i < n; ++i) {
        const Image &im = images[size_t(i)];
        if (im.channels != 1 && im.channels != 3) throw Error("contact_sheet: images must be grey or RGB");
        cell_w = std::max(cell_w, im.width);
        cell_h = std::max(cell_h, im.height);
        if (size_t(i) < captions.size() && !captions[size_t(i)].empty()) {
            const std::vector<std::string> l = lines_of(captions[size_t(i)]);
            caption_lines = std::max(caption_lines, int(l.size()));
            for (const std::string &t : l) cell_w = std::max(cell_w, text_width(t, s));
        }
    }
    const int caption_h = caption_lines ? caption_lines * 9 * s + opt.gap / 2 : 0;
    const int W = opt.gap + cols * (cell_w + opt.gap), H = opt.gap + rows * (cell_h + caption_h + opt.gap);
    if (W > 32767 || H > 32767) throw Error("contact_sheet: the sheet would be larger than 32767 pixels");
    Image sheet(W, H, 3);
    for (size_t i = 0; i < sheet.pixels.size(); ++i) sheet.pixels[i] = opt.background[i % 3];
    Canvas cv(sheet);
    const Rgb tc{opt.text[0], opt.text[1], opt.text[2]};
    for (int i = 0; i < n; ++i) {
        const Image im = to_rgb(images[size_t(i)]);
        const int cx = opt.gap + (i % cols) * (cell_w + opt.gap), cy = opt.gap + (i / cols) * (cell_h + caption_h + opt.gap);
        const int ox = cx + (cell_w - im.width) / 2, oy = cy + (cell_h - im.height) / 2;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x) {
                const uint8_t *p = im.at(x, y);
                cv.set(ox + x, oy + y, {p[0], p[1], p[2]});
            }
        if (size_t(i) < captions.size() && !captions[size_t(i)].empty()) {
            const std::vector<std::string> l = lines_of(captions[size_t(i)]);
            for (size_t j = 0; j < l.size(); ++j)
                text(cv, cx + (cell_w - text_width(l[j], s) + s) / 2, cy + cell_h + opt.gap / 2 + int(j) * 9 * s, l[j],
                     s, tc, false);
        }
    }
    return sheet;
}

}  // namespace srm
