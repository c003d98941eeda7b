// Reading one stage of a run directory for the mode analysis (mode_analysis.hpp).
#include <algorithm>
#include <stdexcept>

#include "analysis/mode_analysis_internal.hpp"
#include "io/config.hpp"
#include "io/csv.hpp"
#include "io/json.hpp"

namespace granshear::analysis {

namespace fs = std::filesystem;
using detail::cd;
using detail::kFieldNames;
using detail::NF;

const char* mode_field_label(int f) {
  return (f >= 0 && f < NF) ? kFieldNames[f] : "?";
}

ModeSeries read_mode_series(const fs::path& dir, int stage) {
  ModeSeries s;
  s.name = dir.filename().string();
  if (s.name.empty()) s.name = dir.parent_path().filename().string();
  const fs::path ts = dir / "timeseries.csv";
  if (!fs::exists(ts)) throw std::runtime_error("no " + ts.string() + " (not a run directory?)");
  // N and box: summary.json when the run has one, else the effective config.toml.
  if (fs::exists(dir / "summary.json")) {
    const nlohmann::ordered_json summary = io::read_json(dir / "summary.json");
    s.N = summary.at("N").get<std::size_t>();
    s.box = summary.at("box").get<double>();
  } else if (fs::exists(dir / "config.toml")) {
    const io::RunConfig cfg = io::load_config(dir / "config.toml");
    if (!cfg.system.N) throw std::runtime_error(dir.string() + "/config.toml: no system.N");
    s.N = static_cast<std::size_t>(*cfg.system.N);
    s.box = cfg.box_length();
  } else {
    throw std::runtime_error("neither summary.json nor config.toml in " + dir.string());
  }
  s.density = static_cast<double>(s.N) / (s.box * s.box * s.box);
  const io::CsvTable table = io::read_csv(ts);
  const std::vector<double> st = table.column_as_double("stage");
  if (st.empty()) throw std::runtime_error(ts.string() + ": no samples");
  const double want =
      stage < 0 ? *std::max_element(st.begin(), st.end()) : static_cast<double>(stage);
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < st.size(); ++r) {
    if (st[r] == want) rows.push_back(r);
  }
  if (rows.empty()) {
    throw std::runtime_error(ts.string() + ": no samples of stage " + std::to_string(stage));
  }
  s.stage = static_cast<int>(want);
  try {
    if (fs::exists(dir / "config.toml")) {
      const io::RunConfig cfg = io::load_config(dir / "config.toml");
      if (static_cast<std::size_t>(s.stage) < cfg.stages.size()) {
        s.stage_name = cfg.stages[static_cast<std::size_t>(s.stage)].name;
      }
    }
  } catch (...) {
  }
  auto column = [&](const std::string& c) {
    const std::vector<double> all = table.column_as_double(c);
    std::vector<double> v;
    v.reserve(rows.size());
    for (std::size_t r : rows) v.push_back(all[r]);
    return v;
  };
  s.time = column("time");
  s.collisions = column("collisions");
  s.T = column("T");
  s.alpha = column("alpha").back();
  s.shear_rate = column("shear_rate").back();
  // Mode numbers from the column names: mode_n_re (m = 1), mode_n_m<m>_re.
  for (const std::string& c : table.columns) {
    if (c == "mode_n_re") {
      s.m.push_back(1);
    } else if (c.rfind("mode_n_m", 0) == 0 && c.size() > 11 && c.substr(c.size() - 3) == "_re") {
      s.m.push_back(std::stoi(c.substr(8, c.size() - 11)));
    }
  }
  std::sort(s.m.begin(), s.m.end());
  if (s.m.empty()) throw std::runtime_error(ts.string() + ": no mode columns (mode_n_re ...)");
  const std::size_t n = rows.size();
  for (int m : s.m) {
    std::vector<cd> amp(n * NF);
    std::vector<double> fl(n * NF);
    for (int f = 0; f < NF; ++f) {
      std::string stem = std::string("mode_") + kFieldNames[f];
      if (m != 1) stem += "_m" + std::to_string(m);
      const std::vector<double> re = column(stem + "_re"), im = column(stem + "_im"),
                                flo = column(stem + "_floor");
      for (std::size_t i = 0; i < n; ++i) {
        amp[i * NF + static_cast<std::size_t>(f)] = {re[i], im[i]};
        fl[i * NF + static_cast<std::size_t>(f)] = flo[i];
      }
    }
    s.amplitude.push_back(std::move(amp));
    s.floor.push_back(std::move(fl));
  }
  return s;
}

}  // namespace granshear::analysis
