#pragma once
// summary.json: per stage, means with statistical errors (block averages) computed from
// timeseries.csv, so that a resumed run summarises exactly what an uninterrupted one does; whether
// the stage is steady (and so whether its means are steady-state rheology), with the reasons; and
// the crystalline order at the stage's end (docs/output-formats.md, "Summary").
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "io/config.hpp"
#include "observables/order_parameter.hpp"

namespace granshear::simulation {

// Fraction of each stage's samples discarded as the transient before averaging.
inline constexpr double kSummarySkipFraction = 0.2;

// Fewer window samples than this and a stage's steadiness is not judged (it is reported unsteady,
// "too few samples"); the same minimum as the reproduction's stationarity test.
inline constexpr std::size_t kSteadyMinSamples = 16;

// The crystalline order measured at the end of a stage (observables/order_parameter.hpp). The
// driver keeps one per finished stage (in its checkpoint) and hands them to the summary.
struct StageOrder {
  std::size_t stage = 0;
  std::uint64_t collisions = 0;
  observables::BraggOrder order;
};
// Measure the order of `s` as the end of `stage` (replacing an earlier entry for that stage).
void record_stage_order(std::vector<StageOrder>& orders, std::size_t stage, const Snapshot& s);
// The same from a snapshot of `grains` grains after `collisions` collisions, given in pieces.
void record_stage_order(std::vector<StageOrder>& orders, std::size_t stage,
                        std::uint64_t collisions, std::size_t grains, const SnapshotPieces& each);
std::string serialize_stage_orders(const std::vector<StageOrder>& orders);
std::vector<StageOrder> parse_stage_orders(const std::string& text);

// Steadiness of one stage's averaging window (after the transient cut), by the reproduction's
// criteria: the stability verdict's sub-criteria (observables/verdict.hpp: FLOW, DENSITY,
// TEMPERATURE_MODE, UNSTEADY_T) and the stationarity test of the mode analysis (a drift of T
// between the window's halves of more than 4 combined standard errors and more than 0.5 %).
// Steady iff none of them holds and the window has at least kSteadyMinSamples samples.
// Series as in VerdictInput (ux_thermal = |u_x(k1)| / sqrt(T), density = |n(k1)| / n,
// temperature = |T(k1)| / T).
struct Steadiness {
  bool steady = false;
  std::vector<std::string> reasons;  // empty when steady; each with its numbers
};
Steadiness judge_steadiness(std::size_t N, std::span<const double> T,
                            std::span<const double> ux_thermal, std::span<const double> density,
                            std::span<const double> temperature,
                            int dimension = 3);  // 2: hard disks (d degrees of freedom)

// The grains of a mixture (docs/mixtures.md), by original id: what summary.json's "mixture"
// block describes. Empty diameters: identical grains.
struct MixtureGrainsInfo {
  std::vector<double> diameter, mass;
  std::vector<std::int32_t> species;  // empty or -1: no labels (a continuous distribution)
};

void write_summary_json(const std::filesystem::path& dir, const io::RunConfig& cfg,
                        std::size_t n_particles, double box,
                        const std::vector<StageOrder>& orders = {},
                        const MixtureGrainsInfo* mixture = nullptr, const char* engine = nullptr);

// The warnings for one stage of a summary (as written by write_summary_json): not steady, and
// still crystalline. Empty if neither; each a full sentence.
std::vector<std::string> stage_warnings(const nlohmann::ordered_json& summary, std::size_t stage);
// Print stage_warnings(dir/summary.json, stage) to stderr, one "warning: ..." line each (also
// with --quiet: warnings are not progress).
void print_stage_warnings(const std::filesystem::path& dir, std::size_t stage);

}  // namespace granshear::simulation
