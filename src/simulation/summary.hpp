#pragma once
// summary.json: per stage, steady-state means with statistical errors (block averages) computed
// from timeseries.csv, so that a resumed run summarises exactly what an uninterrupted one does.
#include <cstddef>
#include <filesystem>

#include "io/config.hpp"

namespace granshear::simulation {

// Fraction of each stage's samples discarded as the transient before averaging.
inline constexpr double kSummarySkipFraction = 0.2;

void write_summary_json(const std::filesystem::path& dir, const io::RunConfig& cfg,
                        std::size_t n_particles, double box);

}  // namespace granshear::simulation
