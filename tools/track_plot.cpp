#include "track_plot.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "earshot/io/atomic_file.hpp"
#include "svg_text.hpp"

namespace earshot::tools {

namespace {

constexpr double kWidth = 760, kPanel = 240, kLeft = 60, kRight = 20, kTop = 44, kGap = 46;

}  // namespace

void write_track_plot_svg(const std::filesystem::path& path, const std::string& clip_name,
                          const std::vector<NamedClip>& methods, double frame_s) {
  std::size_t frames = 1;
  for (const NamedClip& m : methods) frames = std::max(frames, m.clip.truth.size());
  const double duration = static_cast<double>(frames) * frame_s;
  const double height = kTop + static_cast<double>(methods.size()) * (kPanel + kGap);
  const auto x_of = [&](std::size_t f) {
    return kLeft + static_cast<double>(f) * frame_s / duration * (kWidth - kLeft - kRight);
  };
  std::ostringstream svg;
  svg.setf(std::ios::fixed);
  svg.precision(1);
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << height
      << "' font-family='sans-serif' font-size='12'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << kLeft << "' y='24' font-size='15'>Tracks of clip " << svg_escape(clip_name)
      << " (grey: true speakers)</text>\n";
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const double top = kTop + static_cast<double>(m) * (kPanel + kGap);
    const auto y_of = [&](double azimuth) { return top + (180.0 - azimuth) / 360.0 * kPanel; };
    svg << "<text x='" << kLeft << "' y='" << top - 6 << "'>" << svg_escape(methods[m].method)
        << "</text>\n";
    for (int a = -180; a <= 180; a += 90) {
      svg << "<line x1='" << kLeft << "' y1='" << y_of(a) << "' x2='" << kWidth - kRight << "' y2='"
          << y_of(a) << "' stroke='#e5e5e5'/>\n<text x='" << kLeft - 6 << "' y='" << y_of(a) + 4
          << "' text-anchor='end'>" << a << "</text>\n";
    }
    for (int s = 0; s <= static_cast<int>(duration); ++s) {
      const double x = kLeft + s / duration * (kWidth - kLeft - kRight);
      svg << "<text x='" << x << "' y='" << top + kPanel + 16 << "' text-anchor='middle'>" << s
          << " s</text>\n";
    }
    svg << "<rect x='" << kLeft << "' y='" << top << "' width='" << kWidth - kLeft - kRight
        << "' height='" << kPanel << "' fill='none' stroke='black'/>\n";
    const TrackedClip& clip = methods[m].clip;
    for (std::size_t f = 0; f < clip.truth.size(); ++f) {
      for (const IdentifiedAzimuth& o : clip.truth[f]) {
        svg << "<circle cx='" << x_of(f) << "' cy='" << y_of(o.azimuth_deg)
            << "' r='5' fill='#bbbbbb'/>\n";
      }
    }
    // Colours by order of appearance, tracks born in one frame by id: the same picture
    // whatever the order of a frame's rows.
    std::map<std::uint32_t, std::size_t> first_frame;
    for (std::size_t f = 0; f < clip.tracks.size(); ++f) {
      for (const IdentifiedAzimuth& h : clip.tracks[f]) first_frame.emplace(h.id, f);
    }
    std::vector<std::pair<std::size_t, std::uint32_t>> births;
    for (const auto& [id, f] : first_frame) births.push_back({f, id});
    std::sort(births.begin(), births.end());
    std::map<std::uint32_t, std::size_t> colour_of;
    for (const auto& [f, id] : births) colour_of.emplace(id, colour_of.size());
    std::set<std::uint32_t> labelled;
    for (std::size_t f = 0; f < clip.tracks.size(); ++f) {
      for (const IdentifiedAzimuth& h : clip.tracks[f]) {
        const char* colour = kSvgColours[colour_of.at(h.id) % std::size(kSvgColours)];
        svg << "<circle cx='" << x_of(f) << "' cy='" << y_of(h.azimuth_deg) << "' r='2.5' fill='"
            << colour << "'/>\n";
        if (labelled.insert(h.id).second) {
          svg << "<text x='" << x_of(f) + 4 << "' y='" << y_of(h.azimuth_deg) - 5 << "' fill='"
              << colour << "'>" << h.id << "</text>\n";
        }
      }
    }
  }
  svg << "</svg>\n";
  const std::string text = svg.str();
  io::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace earshot::tools
