#pragma once
// The paper's five classical baselines (section on baseline methods), all on the
// spatial covariance of 7 blocks of 2048 samples per frame over 100-8000 Hz and a grid
// of every azimuth degree at a few elevations. Each turns a frame into a 360-bin score
// in [0, 1] (docs/BASELINES.md gives the formulas):
//   srp-phat   mean over bins and pairs of the PHAT-weighted steered cross power
//   srp-nonlin the same with GCC-NONLIN's 1 - tanh(alpha sqrt(2 - 2 cos)) per bin
//   mvdr-snr   mean over bins of SNR/(1+SNR) of an MVDR beam (its share of the power)
//   sevd-music MUSIC, one signal per bin, spatially white noise; per-bin spectra
//              normalized to peak 1 and averaged
//   gevd-music the same with the generalized eigenvectors of (R, R_noise)

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "earshot/core/array_geometry.hpp"
#include "earshot/core/localizer.hpp"
#include "earshot/core/spatial_covariance.hpp"

namespace earshot {

enum class BaselineMethod { srp_phat, srp_nonlin, mvdr_snr, sevd_music, gevd_music };

const char* to_string(BaselineMethod method);
// Throws std::invalid_argument listing the names.
BaselineMethod baseline_from_string(const std::string& name);
bool is_baseline_name(const std::string& name);
const std::vector<std::string>& baseline_names();

struct BaselineOptions {
  CovarianceConfig covariance;
  // Planar arrays see +e and -e alike; a few non-negative elevations cover the paper's
  // -39..56 degree range.
  std::vector<double> elevations_deg = {0.0, 15.0, 30.0, 45.0, 60.0};
  double speed_of_sound = 343.0;
};

// Throws std::invalid_argument for gevd-music without a noise covariance (or with one
// of the wrong size), and for bad options.
std::unique_ptr<Localizer> make_baseline(
    BaselineMethod method, const ArrayGeometry& array, const BaselineOptions& options = {},
    const std::optional<std::vector<CovarianceMatrix>>& noise_covariance = std::nullopt);

}  // namespace earshot
