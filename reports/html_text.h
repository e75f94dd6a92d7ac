#pragma once

#include <string>

namespace ident {

/// Text made safe inside HTML elements and quoted attributes.
std::string HtmlEscape(const std::string& text);

/// One number through a printf format ("%.4g").
std::string FormatNumber(const char* format, double value);

}  // namespace ident
