#pragma once
// Resources of a run's job (Slurm: --cpus-per-task, --mem, --time, --partition, --account), read
// from the sweep file's [resources], [[resources.when]] and [[point]] tables (docs/cluster.md).
#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>

namespace granshear::apps::sweep {

struct Resources {
  int cores = 1;
  std::int64_t mem_mb = 1000;
  std::int64_t runtime_min = 60;
  std::string partition, account;  // empty: the profile's or the site's default
};

struct ResourceOverride {
  std::optional<int> cores;
  std::optional<std::int64_t> mem_mb, runtime_min;
  std::optional<std::string> partition, account;
  bool empty() const { return !cores && !mem_mb && !runtime_min && !partition && !account; }
  void apply(Resources& r) const {
    if (cores) r.cores = *cores;
    if (mem_mb) r.mem_mb = *mem_mb;
    if (runtime_min) r.runtime_min = *runtime_min;
    if (partition) r.partition = *partition;
    if (account) r.account = *account;
  }
};

// The keys resource_keys reads, for the allowed-key lists of the tables that hold them.
inline const char* const kResourceKeys[] = {"cores", "memory", "time", "partition", "account"};

// cores: 1 .. 4096.
int cores_value(const toml::node& n, const std::string& key);
// "500M", "4G", "1.5G", "2048" (MB) or an integer (MB). Units as Slurm: K, M, G, T = 1024^k bytes.
std::int64_t memory_value(const toml::node& n, const std::string& key);
// Slurm time formats: "MM", "MM:SS", "HH:MM:SS", "D-HH", "D-HH:MM", "D-HH:MM:SS", or an integer
// number of minutes. Returned in whole minutes (rounded up).
std::int64_t time_value(const toml::node& n, const std::string& key);
// A Slurm partition or account name: letters, digits and _ . - (1 .. 64 characters).
std::string slurm_name_value(const toml::node& n, const std::string& key);
// minutes as D-HH:MM:SS.
std::string slurm_time(std::int64_t minutes);
// The resource keys (cores, memory, time, partition, account) of a table.
ResourceOverride resource_keys(const toml::table& t, const std::string& section);

}  // namespace granshear::apps::sweep
