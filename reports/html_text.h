#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace ident {

/// Text made safe inside HTML elements and quoted attributes.
std::string HtmlEscape(const std::string& text);

/// One number through a printf format ("%.4g").
std::string FormatNumber(const char* format, double value);

/// `j` as text to put inside <script type='application/json'>: "</" is
/// written "<\/" so that no string in it ends the element early.
std::string JsonForScript(const nlohmann::json& j);

}  // namespace ident
