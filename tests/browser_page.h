#pragma once

// Pages the toolkit writes, opened as a user opens them: in headless
// Chromium (WebGL through its software renderer), then read back from the
// rendered DOM or from a screenshot's pixels.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ident::testing {

/// The DOM after the page's scripts ran, for `html` opened with `hash`
/// ("" for none; "poses=1,2" becomes file://html#poses=1,2).
std::string RenderedDom(const std::string& html, const std::string& hash = "");

/// A screenshot of the page's top, width x height pixels, RGBA row by row.
struct Screenshot {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  bool ok() const { return width > 0; }
};
/// Takes it and, when `png` is not "", keeps the PNG there.
Screenshot TakeScreenshot(const std::string& html, const std::string& hash,
                          int width, int height, const std::string& png = "");

/// The value of attribute `name` in an element's opening tag ("" if none).
std::string Attribute(const std::string& tag, const std::string& name);

/// One axis tick a plot drew: its value, where its mark is (px) and its
/// label's text.
struct DrawnTick {
  double value = 0.0;
  double pixel = 0.0;
  std::string label;
};

/// What a plot drew: its axis ranges, plot area, points (pixels), limit
/// lines (their pixel y), bars (histograms: x, y, width, height in px) and
/// ticks per axis.
struct DrawnPlot {
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0, left = 0, top = 0, width = 0,
         height = 0;
  std::vector<Eigen::Vector2d> points;
  std::vector<double> limit_y;
  int limit_boxes = 0;
  std::vector<Eigen::Vector4d> bars;
  std::vector<DrawnTick> x_ticks, y_ticks;
  /// Every polyline by its data-name (`points` is the plot's own).
  std::map<std::string, std::vector<Eigen::Vector2d>> lines;
  /// Shaded x ranges: their pixel x from and to, and data-from/data-to.
  struct Band {
    double x = 0, width = 0, from = 0, to = 0;
    std::string label;
  };
  std::vector<Band> bands;
  /// Limits drawn: lines and boxes.
  int limit_lines() const {
    return static_cast<int>(limit_y.size()) + limit_boxes;
  }
  /// A drawn point back in data units.
  Eigen::Vector2d Data(const Eigen::Vector2d& p) const {
    return {x0 + (p.x() - left) / width * (x1 - x0),
            y1 - (p.y() - top) / height * (y1 - y0)};
  }
};

/// Every <svg class="plot"> of a rendered DOM by its data-series.
std::map<std::string, DrawnPlot> Plots(const std::string& dom);

/// A plot's ticks: at least three per axis, evenly stepped by 1, 2 or 5
/// times a power of ten, inside the axis, each mark where its value maps
/// and labelled with that value (gtest expectations).
void ExpectTicksReadBack(const DrawnPlot& plot);

/// The drawn points of a line, back in data units, against xs and ys: the
/// same count, each within 1e-5 of its axis's range (gtest expectations).
void ExpectLineReadsBack(const DrawnPlot& plot,
                         const std::vector<Eigen::Vector2d>& drawn,
                         const std::vector<double>& xs,
                         const std::vector<double>& ys);

/// The rows of the table with id `id` that have cells (<td>), each as its
/// data-index and its cells' text; a cell holding an SVG bar gives the
/// bar's width.
struct TableRow {
  int index = 0;
  std::vector<std::string> cells;
};
std::vector<TableRow> TableRows(const std::string& dom, const std::string& id);

/// The text inside the element with id `id` ("" when there is none).
std::string ElementText(const std::string& dom, const std::string& id);

}  // namespace ident::testing
