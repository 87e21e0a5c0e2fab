#pragma once
// The git revision --version names (cmake/WriteRevision.cmake writes its definition at
// build time). An array of fixed size in a file of its own: a revision of another length
// ("-dirty") then moves nothing else in the binary, so two builds of one source tree at two
// commits differ only in these bytes (scripts/report_cache.py relies on it).
#include <cstddef>

namespace earshot {
inline constexpr std::size_t kRevisionCapacity = 64;
extern const char kRevision[kRevisionCapacity];
}  // namespace earshot
