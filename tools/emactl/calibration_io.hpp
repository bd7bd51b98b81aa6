// emactl calibrate's files: field-probe readings in, the [coils] TOML snippet and JSON matrices out.
#pragma once

#include "tools/emactl/actuation_fit.hpp"

#include <Eigen/Dense>

#include <optional>
#include <string>

namespace ema::tools::emactl {

/// Reads a probe CSV (a header line, then per row coils currents [A] and axes gradients [T/m]); every
/// row's gradient gets the 1-sigma sigma_tpm. nullopt and error naming the file, the line and the cell
/// (or the column count) when a row is not that.
std::optional<FitInput> read_probe_csv(const std::string& path, int coils, int axes, double sigma_tpm,
                                       std::string& error);

/// The [coils] actuation_tpm_per_a TOML of a fit, with a comment naming its source and figures.
std::string toml_snippet(const ActuationFit& f, const std::string& source);

/// A matrix as JSON rows.
std::string matrix_json(const Eigen::MatrixXd& m);

}  // namespace ema::tools::emactl
