#include "tests/browser_page.h"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "tests/test_support.h"

namespace ident::testing {
namespace {

std::string StdoutOf(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[65536];
  std::size_t got;
  while ((got = fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    out.append(buffer, got);
  }
  pclose(pipe);
  return out;
}

// Headless Chromium with a profile of its own (tests run in parallel); its
// WebGL falls back to the software renderer.
std::string Chromium(const std::string& profile, const std::string& args,
                     const std::string& html, const std::string& hash) {
  return "timeout 120 chromium --headless --no-sandbox --disable-gpu"
         " --disable-dev-shm-usage --hide-scrollbars --user-data-dir=" +
         profile + " " + args + " 'file://" + html +
         (hash.empty() ? "" : "#" + hash) + "' 2>/dev/null";
}

std::string Unescaped(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t at = 0; (at = s.find(from, at)) != std::string::npos;
         ++at) {
      s.replace(at, std::string(from).size(), to);
    }
  }
  return s;
}

}  // namespace

std::string RenderedDom(const std::string& html, const std::string& hash) {
  const std::string profile = UniqueTempPath("chromium_profile");
  const std::string dom =
      StdoutOf(Chromium(profile, "--dump-dom", html, hash));
  std::filesystem::remove_all(profile);
  return dom;
}

Screenshot TakeScreenshot(const std::string& html, const std::string& hash,
                          int width, int height, const std::string& png) {
  const std::string profile = UniqueTempPath("chromium_profile");
  const std::string file = png.empty() ? UniqueTempPath("screenshot.png") : png;
  StdoutOf(Chromium(profile,
                    "--window-size=" + std::to_string(width) + "," +
                        std::to_string(height) + " --screenshot=" + file,
                    html, hash));
  std::filesystem::remove_all(profile);
  Screenshot shot;
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&image, file.c_str()) == 0) return shot;
  image.format = PNG_FORMAT_RGBA;
  shot.rgba.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, shot.rgba.data(), 0, nullptr) ==
      0) {
    return {};
  }
  shot.width = static_cast<int>(image.width);
  shot.height = static_cast<int>(image.height);
  if (png.empty()) std::filesystem::remove(file);
  return shot;
}

std::string Attribute(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t at = tag.find(key);
  if (at == std::string::npos) return "";
  const std::size_t begin = at + key.size();
  return tag.substr(begin, tag.find('"', begin) - begin);
}

std::map<std::string, DrawnPlot> Plots(const std::string& dom) {
  std::map<std::string, DrawnPlot> plots;
  auto tag_at = [&](const std::string& body, std::size_t at) {
    return body.substr(at, body.find('>', at) - at);
  };
  for (std::size_t at = dom.find("<svg "); at != std::string::npos;
       at = dom.find("<svg ", at + 1)) {
    const std::string tag = tag_at(dom, at);
    if (Attribute(tag, "class") != "plot") continue;
    const std::size_t end = dom.find("</svg>", at);
    const std::string body = dom.substr(at, end - at);
    DrawnPlot p;
    p.x0 = std::stod(Attribute(tag, "data-x0"));
    p.x1 = std::stod(Attribute(tag, "data-x1"));
    p.y0 = std::stod(Attribute(tag, "data-y0"));
    p.y1 = std::stod(Attribute(tag, "data-y1"));
    p.left = std::stod(Attribute(tag, "data-left"));
    p.top = std::stod(Attribute(tag, "data-top"));
    p.width = std::stod(Attribute(tag, "data-width"));
    p.height = std::stod(Attribute(tag, "data-height"));
    for (std::size_t l = body.find("<line "); l != std::string::npos;
         l = body.find("<line ", l + 1)) {
      const std::string line = tag_at(body, l);
      if (Attribute(line, "class") == "limit") {
        p.limit_y.push_back(std::stod(Attribute(line, "y1")));
      }
    }
    for (std::size_t r = body.find("<rect "); r != std::string::npos;
         r = body.find("<rect ", r + 1)) {
      const std::string rect = tag_at(body, r);
      if (Attribute(rect, "class") == "limit") ++p.limit_boxes;
      if (Attribute(rect, "class") != "bar") continue;
      p.bars.emplace_back(std::stod(Attribute(rect, "x")),
                          std::stod(Attribute(rect, "y")),
                          std::stod(Attribute(rect, "width")),
                          std::stod(Attribute(rect, "height")));
    }
    for (std::size_t g = body.find("<g class=\"tick\""); g != std::string::npos;
         g = body.find("<g class=\"tick\"", g + 1)) {
      const std::string group = tag_at(body, g);
      const bool x = Attribute(group, "data-axis") == "x";
      const std::string mark = tag_at(body, body.find("<line ", g));
      const std::size_t text = body.find('>', body.find("<text ", g)) + 1;
      (x ? p.x_ticks : p.y_ticks)
          .push_back({std::stod(Attribute(group, "data-value")),
                      std::stod(Attribute(mark, x ? "x1" : "y1")),
                      Unescaped(body.substr(text, body.find('<', text) - text))});
    }
    for (std::size_t r = body.find("<rect "); r != std::string::npos;
         r = body.find("<rect ", r + 1)) {
      const std::string rect = tag_at(body, r);
      if (Attribute(rect, "class") != "band") continue;
      const std::size_t title = body.find("<title>", r);
      p.bands.push_back(
          {std::stod(Attribute(rect, "x")), std::stod(Attribute(rect, "width")),
           std::stod(Attribute(rect, "data-from")),
           std::stod(Attribute(rect, "data-to")),
           title == std::string::npos
               ? std::string()
               : body.substr(title + 7, body.find("</title>", title) - title - 7)});
    }
    const std::string series = Attribute(tag, "data-series");
    bool first = true;
    for (std::size_t l = body.find("<polyline "); l != std::string::npos;
         l = body.find("<polyline ", l + 1)) {
      const std::string line = tag_at(body, l);
      std::vector<Eigen::Vector2d> drawn;
      std::istringstream points(Attribute(line, "points"));
      double x, y;
      char comma;
      while (points >> x >> comma >> y) drawn.emplace_back(x, y);
      const std::string name = Attribute(line, "data-name");
      if (name == series || (first && name.empty())) p.points = drawn;
      first = false;
      p.lines[name] = std::move(drawn);
    }
    plots[series] = p;
  }
  return plots;
}

void ExpectTicksReadBack(const DrawnPlot& p) {
  for (const bool x : {true, false}) {
    SCOPED_TRACE(x ? "x axis" : "y axis");
    const std::vector<DrawnTick>& ticks = x ? p.x_ticks : p.y_ticks;
    ASSERT_GE(ticks.size(), 3u);
    const double step = ticks[1].value - ticks[0].value;
    const double decade = std::pow(10.0, std::floor(std::log10(step)));
    const double mantissa = step / decade;
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << step;
    const double lo = x ? p.x0 : p.y0, hi = x ? p.x1 : p.y1;
    for (size_t k = 0; k < ticks.size(); ++k) {
      const DrawnTick& t = ticks[k];
      if (k > 0) {
        EXPECT_NEAR(t.value - ticks[k - 1].value, step, 1e-9 * step);
      }
      EXPECT_GE(t.value, lo - 1e-9 * (hi - lo));
      EXPECT_LE(t.value, hi + 1e-9 * (hi - lo));
      const Eigen::Vector2d at =
          p.Data(x ? Eigen::Vector2d(t.pixel, 0) : Eigen::Vector2d(0, t.pixel));
      EXPECT_NEAR(x ? at.x() : at.y(), t.value, 1e-6 * (hi - lo));
      EXPECT_DOUBLE_EQ(std::stod(t.label), t.value) << t.label;
    }
  }
}

void ExpectLineReadsBack(const DrawnPlot& p,
                         const std::vector<Eigen::Vector2d>& drawn,
                         const std::vector<double>& xs,
                         const std::vector<double>& ys) {
  ASSERT_EQ(drawn.size(), xs.size());
  ASSERT_EQ(xs.size(), ys.size());
  const double tx = 1e-5 * (p.x1 - p.x0), ty = 1e-5 * (p.y1 - p.y0);
  int off = 0;
  for (size_t k = 0; k < drawn.size(); ++k) {
    const Eigen::Vector2d v = p.Data(drawn[k]);
    off += std::abs(v.x() - xs[k]) > tx || std::abs(v.y() - ys[k]) > ty;
  }
  EXPECT_EQ(off, 0) << "of " << drawn.size() << " points";
}

std::vector<TableRow> TableRows(const std::string& dom, const std::string& id) {
  std::vector<TableRow> rows;
  const std::size_t begin = dom.find(" id=\"" + id + "\"");
  if (begin == std::string::npos) return rows;
  const std::string table = dom.substr(begin, dom.find("</table>", begin) - begin);
  for (std::size_t tr = table.find("<tr"); tr != std::string::npos;
       tr = table.find("<tr", tr + 1)) {
    const std::size_t end = std::min(table.find("</tr>", tr), table.size());
    const std::string row = table.substr(tr, end - tr);
    TableRow r;
    const std::string index = Attribute(row.substr(0, row.find('>')), "data-index");
    if (index.empty()) continue;
    r.index = std::stoi(index);
    for (std::size_t td = row.find("<td"); td != std::string::npos;
         td = row.find("<td", td + 1)) {
      const std::size_t open = row.find('>', td) + 1;
      const std::string cell = row.substr(open, row.find("</td>", open) - open);
      const std::size_t rect = cell.find("<rect");
      r.cells.push_back(rect == std::string::npos
                            ? Unescaped(cell)
                            : Attribute(cell.substr(rect), "width"));
    }
    rows.push_back(r);
  }
  return rows;
}

std::string ElementText(const std::string& dom, const std::string& id) {
  const std::size_t at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t begin = dom.find('>', at) + 1;
  return Unescaped(dom.substr(begin, dom.find("</", begin) - begin));
}

}  // namespace ident::testing
