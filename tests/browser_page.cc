#include "tests/browser_page.h"

#include <png.h>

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
    const std::size_t polyline = body.find("<polyline ");
    if (polyline != std::string::npos) {
      std::istringstream points(Attribute(tag_at(body, polyline), "points"));
      double x, y;
      char comma;
      while (points >> x >> comma >> y) p.points.emplace_back(x, y);
    }
    plots[Attribute(tag, "data-series")] = p;
  }
  return plots;
}

std::string ElementText(const std::string& dom, const std::string& id) {
  const std::size_t at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t begin = dom.find('>', at) + 1;
  return Unescaped(dom.substr(begin, dom.find("</", begin) - begin));
}

}  // namespace ident::testing
