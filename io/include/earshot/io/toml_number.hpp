#pragma once
// A TOML number as a double, whether written as a float or an integer. toml++'s own
// node.value<double>() answers nothing for an integer that a double cannot hold exactly
// (300000000000000002), which readers took for "no number" or, unchecked, crashed on; the
// range checks that follow refuse such a value by its size instead. Needs toml++ (header only).

#include <toml++/toml.h>
#include <optional>

namespace earshot::io {

inline std::optional<double> toml_number(const toml::node& node) {
  if (const auto* real = node.as_floating_point()) return real->get();
  if (const auto* whole = node.as_integer()) return static_cast<double>(whole->get());
  return std::nullopt;
}

}  // namespace earshot::io
