#pragma once
// What the command line's SVG plots share: text escaping and one palette.

#include <string>

namespace earshot::tools {

inline constexpr const char* kSvgColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                              "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

// `text` with <, > and & escaped, for an SVG text node.
inline std::string svg_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace earshot::tools
