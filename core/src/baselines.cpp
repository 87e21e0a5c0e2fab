#include "earshot/core/baselines.hpp"

#include <stdexcept>

#include "baseline_spectra.hpp"
#include "earshot/core/direction_grid.hpp"
#include "earshot/core/doa_coding.hpp"

namespace earshot {

namespace {

struct NamedMethod {
  BaselineMethod method;
  const char* name;
};
constexpr NamedMethod kMethods[] = {
    {BaselineMethod::srp_phat, "srp-phat"},     {BaselineMethod::srp_nonlin, "srp-nonlin"},
    {BaselineMethod::mvdr_snr, "mvdr-snr"},     {BaselineMethod::sevd_music, "sevd-music"},
    {BaselineMethod::gevd_music, "gevd-music"},
};

// Frame -> covariances -> per-direction spectrum -> best elevation per azimuth.
class BaselineLocalizer final : public Localizer {
 public:
  BaselineLocalizer(BaselineMethod method, const ArrayGeometry& array,
                    const BaselineOptions& options,
                    const std::optional<std::vector<CovarianceMatrix>>& noise)
      : method_(method),
        channels_(array.size()),
        estimator_(options.covariance, array.size()),
        grid_(array, options.covariance, options.elevations_deg, options.speed_of_sound,
              kAzimuthBins),
        per_direction_(grid_.direction_count()) {
    switch (method) {
      case BaselineMethod::srp_phat: spectrum_ = detail::make_srp_phat(array, grid_); break;
      case BaselineMethod::srp_nonlin:
        spectrum_ = detail::make_srp_nonlin(array, grid_, options.covariance.sample_rate_hz,
                                            options.speed_of_sound);
        break;
      case BaselineMethod::mvdr_snr: spectrum_ = detail::make_mvdr_snr(grid_); break;
      case BaselineMethod::sevd_music: spectrum_ = detail::make_sevd_music(grid_); break;
      case BaselineMethod::gevd_music:
        if (!noise) {
          throw std::invalid_argument(
              "gevd-music needs the covariance of a noise-only recording (--noise NOISE.wav)");
        }
        spectrum_ = detail::make_gevd_music(grid_, *noise);
        break;
    }
  }

  std::string name() const override { return to_string(method_); }
  std::size_t input_size() const override { return estimator_.config().frame * channels_; }

  void localize(std::span<const float> interleaved_window, std::span<float> scores) override {
    if (scores.size() != kAzimuthBins) {
      throw std::invalid_argument("localize: scores must hold 360 values");
    }
    estimator_.estimate(interleaved_window, covariance_);
    spectrum_->compute(covariance_, grid_, per_direction_);
    grid_.best_over_elevations(per_direction_, scores);
  }

 private:
  BaselineMethod method_;
  std::size_t channels_;
  SpatialCovarianceEstimator estimator_;
  DirectionGrid grid_;
  std::vector<CovarianceMatrix> covariance_;
  std::vector<float> per_direction_;
  std::unique_ptr<detail::BaselineSpectrum> spectrum_;
};

}  // namespace

const char* to_string(BaselineMethod method) {
  for (const NamedMethod& m : kMethods) {
    if (m.method == method) return m.name;
  }
  return "?";
}

const std::vector<std::string>& baseline_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const NamedMethod& m : kMethods) v.emplace_back(m.name);
    return v;
  }();
  return names;
}

bool is_baseline_name(const std::string& name) {
  for (const NamedMethod& m : kMethods) {
    if (name == m.name) return true;
  }
  return false;
}

BaselineMethod baseline_from_string(const std::string& name) {
  for (const NamedMethod& m : kMethods) {
    if (name == m.name) return m.method;
  }
  std::string list;
  for (const std::string& n : baseline_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("method '" + name + "': expected one of " + list);
}

std::unique_ptr<Localizer> make_baseline(
    BaselineMethod method, const ArrayGeometry& array, const BaselineOptions& options,
    const std::optional<std::vector<CovarianceMatrix>>& noise_covariance) {
  return std::make_unique<BaselineLocalizer>(method, array, options, noise_covariance);
}

}  // namespace earshot
