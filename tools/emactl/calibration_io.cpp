#include "tools/emactl/calibration_io.hpp"

#include "firmware/config/config_reader.hpp"
#include "tools/emactl/context.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace ema::tools::emactl {

std::optional<FitInput> read_probe_csv(const std::string& path, int coils, int axes, double sigma_tpm, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot read";
    return std::nullopt;
  }
  std::string line;
  std::getline(in, line);  // header: i0_a..i{n-1}_a, g0_tpm..
  std::vector<std::vector<double>> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(v)) {
        error = path + ":" + std::to_string(lineno) + ": '" + cell + "' is not a finite number";
        return std::nullopt;
      }
      r.push_back(v);
    }
    if (static_cast<int>(r.size()) != coils + axes) {
      error = path + ":" + std::to_string(lineno) + ": " + std::to_string(r.size()) + " columns, expected " +
              std::to_string(coils) + " currents [A] and " + std::to_string(axes) + " gradients [T/m]";
      return std::nullopt;
    }
    rows.push_back(std::move(r));
  }
  FitInput f;
  const auto k = static_cast<Eigen::Index>(rows.size());
  f.currents_a.resize(k, coils);
  f.gradient_tpm.resize(k, axes);
  f.sigma_tpm = Eigen::VectorXd::Constant(k, sigma_tpm);
  for (Eigen::Index i = 0; i < k; ++i) {
    for (int j = 0; j < coils; ++j) f.currents_a(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    for (int a = 0; a < axes; ++a) f.gradient_tpm(i, a) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(coils + a)];
  }
  return f;
}

std::string toml_snippet(const ActuationFit& f, const std::string& source) {
  std::ostringstream s;
  s << "# identified by emactl calibrate (" << source << "); rank " << f.rank << ", condition "
    << firmware::number_text(f.condition) << ", chi2 " << firmware::number_text(f.chi2) << " for " << f.dof << " dof\n";
  s << "[coils]\nactuation_tpm_per_a = [\n";
  for (Eigen::Index r = 0; r < f.actuation_tpm_per_a.rows(); ++r) {
    s << "  [";
    for (Eigen::Index c = 0; c < f.actuation_tpm_per_a.cols(); ++c)
      s << (c ? ", " : "") << firmware::number_text(std::round(f.actuation_tpm_per_a(r, c) * 1e9) / 1e9);
    s << "],\n";
  }
  s << "]\n";
  return s.str();
}

std::string matrix_json(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s << "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    s << (r ? ", " : "") << "[";
    for (Eigen::Index c = 0; c < m.cols(); ++c) s << (c ? ", " : "") << json_number(m(r, c));
    s << "]";
  }
  return s.str() + "]";
}

}  // namespace ema::tools::emactl
