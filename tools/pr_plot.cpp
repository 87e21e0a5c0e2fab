#include "pr_plot.hpp"

#include <sstream>

#include "earshot/io/atomic_file.hpp"
#include "svg_text.hpp"

namespace earshot::tools {

namespace {

constexpr double kWidth = 640, kHeight = 520;
constexpr double kLeft = 70, kRight = 190, kTop = 50, kBottom = 60;

double x_of(double recall) { return kLeft + recall * (kWidth - kLeft - kRight); }
double y_of(double precision) { return kHeight - kBottom - precision * (kHeight - kTop - kBottom); }

}  // namespace

void write_pr_plot_svg(const std::filesystem::path& path, const std::vector<NamedCurve>& curves,
                       const std::string& title) {
  std::ostringstream svg;
  svg.setf(std::ios::fixed);
  svg.precision(1);
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kWidth << "' height='" << kHeight
      << "' font-family='sans-serif' font-size='13'>\n"
      << "<rect width='100%' height='100%' fill='white'/>\n"
      << "<text x='" << kLeft << "' y='30' font-size='15'>" << svg_escape(title) << "</text>\n";
  for (int t = 0; t <= 10; ++t) {  // grid and tick labels every 0.1
    const double v = t / 10.0;
    svg << "<line x1='" << x_of(v) << "' y1='" << y_of(0) << "' x2='" << x_of(v) << "' y2='"
        << y_of(1) << "' stroke='#e5e5e5'/>\n"
        << "<line x1='" << x_of(0) << "' y1='" << y_of(v) << "' x2='" << x_of(1) << "' y2='"
        << y_of(v) << "' stroke='#e5e5e5'/>\n";
    if (t % 2 == 0) {
      svg << "<text x='" << x_of(v) << "' y='" << y_of(0) + 18 << "' text-anchor='middle'>" << v
          << "</text>\n<text x='" << x_of(0) - 8 << "' y='" << y_of(v) + 4 << "' text-anchor='end'>"
          << v << "</text>\n";
    }
  }
  svg << "<rect x='" << x_of(0) << "' y='" << y_of(1) << "' width='" << x_of(1) - x_of(0)
      << "' height='" << y_of(0) - y_of(1) << "' fill='none' stroke='black'/>\n"
      << "<text x='" << (x_of(0) + x_of(1)) / 2 << "' y='" << kHeight - 20
      << "' text-anchor='middle'>recall</text>\n"
      << "<text transform='translate(20," << (y_of(0) + y_of(1)) / 2
      << ") rotate(-90)' text-anchor='middle'>precision</text>\n";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const char* colour = kSvgColours[c % std::size(kSvgColours)];
    const PrecisionRecallCurve& curve = curves[c].curve;
    svg << "<polyline fill='none' stroke='" << colour << "' stroke-width='2' points='";
    for (const PrecisionRecallPoint& p : curve.points) {
      svg << x_of(p.recall) << ',' << y_of(p.precision) << ' ';
    }
    svg << "'/>\n";
    if (curve.best_f1.f1 > 0.0) {
      svg << "<circle cx='" << x_of(curve.best_f1.recall) << "' cy='"
          << y_of(curve.best_f1.precision) << "' r='4' fill='" << colour << "'/>\n";
    }
    const double ly = kTop + 10 + 40.0 * static_cast<double>(c);
    svg << "<line x1='" << kWidth - kRight + 15 << "' y1='" << ly << "' x2='"
        << kWidth - kRight + 40 << "' y2='" << ly << "' stroke='" << colour
        << "' stroke-width='3'/>\n<text x='" << kWidth - kRight + 46 << "' y='" << ly + 4 << "'>"
        << svg_escape(curves[c].name) << "</text>\n";
    svg.precision(3);
    svg << "<text x='" << kWidth - kRight + 46 << "' y='" << ly + 20
        << "' font-size='11' fill='#555'>AP " << curve.average_precision << ", F1 "
        << curve.best_f1.f1 << "</text>\n";
    svg.precision(1);
  }
  svg << "</svg>\n";

  const std::string text = svg.str();
  io::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace earshot::tools
