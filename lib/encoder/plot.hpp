// plot.hpp - line plots and contact sheets as images, with no plotting
// package: the evaluation writes its figures (PSNR against rate, the
// paper's Figs. 9 and 11-13) as PNG files from the same binary that
// measures them, and the README shows renders side by side.
//
// Text uses a built-in 5x7 pixel font (printable ASCII), drawn at an integer
// scale; characters outside it are drawn as '?'. Everything is drawn with
// integer pixel operations, so the same input gives the same image.
#ifndef SRMESH_PLOT_HPP
#define SRMESH_PLOT_HPP

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "png.hpp"

namespace srm {

// One named line: points (x[i], y[i]) joined in their order. Points with a
// non-finite coordinate (or x <= 0 on a log axis) are skipped and break the
// line there.
struct Series {
    std::string name;
    std::vector<double> x, y;
};

struct PlotOptions {
    int width = 800, height = 500;  // 200..8192 each
    std::string title, x_label, y_label;
    bool log_x = false;             // base-10 x axis
    // Axis ranges; NaN: from the data, widened to whole ticks (decades on a
    // log axis).
    static constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();
    double x_min = kAuto, x_max = kAuto, y_min = kAuto, y_max = kAuto;
    bool markers = true;            // a shape per series at each point
    bool grid = true;               // light lines at the ticks
    int font_scale = 2;             // 1..4: pixels per font pixel
    int line_width = 2;             // 1..8 pixels
};

// A line plot as an RGB image: title on top, axes with ticks and numeric
// labels, axis labels (y written upwards), the series in distinct colours
// and markers, and a legend in the corner of the plot area the data leaves
// most free. Throws srm::Error for sizes out of range, x and y of different
// lengths, or a range whose minimum is not below its maximum.
Image plot(const std::vector<Series> &series, const PlotOptions &opt);

// Width in pixels of one line of text at `scale` (6 scale per character,
// the last one's spacing included).
int text_width(const std::string &text, int scale);
// Draws one line of text with its top-left corner at (x, y), clipped to the
// image (grey images take rgb[0]). `upward` writes it from (x, y) upwards,
// rotated a quarter turn, (x, y) then being its bottom-left corner.
void draw_text(Image &img, int x, int y, const std::string &text, int scale, const uint8_t rgb[3],
               bool upward = false);

struct SheetOptions {
    int columns = 0;                    // 0: all in one row
    int gap = 12;                       // pixels between and around cells
    int caption_scale = 2;              // 1..4
    uint8_t background[3] = {255, 255, 255};
    uint8_t text[3] = {0, 0, 0};
};

// Images side by side in a grid, row by row, each centred in a cell as
// large as the largest image, its caption (lines split at '\n') centred
// under it. Grey images are turned to RGB. `captions` may be shorter than
// `images` (missing ones are empty). Throws srm::Error with no images.
Image contact_sheet(const std::vector<Image> &images, const std::vector<std::string> &captions,
                    const SheetOptions &opt);

}  // namespace srm

#endif  // SRMESH_PLOT_HPP
