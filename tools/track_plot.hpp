#pragma once
// One clip's tracks against its true speakers over time, as a standalone SVG: a panel per
// method, azimuth (-180..180 deg) against time, the truth as grey bands, each track's
// points in its own colour, labelled with its id where it starts.

#include <filesystem>
#include <string>
#include <vector>

#include "earshot/core/track_evaluation.hpp"

namespace earshot::tools {

struct NamedClip {
  std::string method;
  TrackedClip clip;
};

// `frame_s`: seconds between frames. Written atomically; throws io::FileError.
void write_track_plot_svg(const std::filesystem::path& path, const std::string& clip_name,
                          const std::vector<NamedClip>& methods, double frame_s);

}  // namespace earshot::tools
