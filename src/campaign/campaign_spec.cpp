#include "campaign/campaign_spec.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/yaml_reader.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::campaign {

using common::YamlMap;
using common::YamlValue;

namespace {

// Folder names and CSV cells: letters, digits, '_', '-', without a leading '-'.
bool isPlainName(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.front() == '-') return false;
  for (char c : name) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!plain) return false;
  }
  return true;
}

std::string plainName(const YamlValue& value) {
  const std::string name = value.asString();
  if (!isPlainName(name)) value.fail("expected a name of 1-64 letters, digits, '_' or '-' (not starting with '-')");
  return name;
}

std::string resolvedPath(const std::string& path, const std::string& base_dir) {
  const std::filesystem::path p(path);
  return (p.is_absolute() ? p : std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::pair<double, double> range(YamlMap& map, const std::string& key, std::pair<double, double> fallback) {
  const std::optional<YamlValue> value = map.optional(key);
  if (!value) return fallback;
  const Eigen::Vector2d v = value->asVector2();
  if (!(v.x() <= v.y())) value->fail("expected [min, max] with min <= max");
  return {v.x(), v.y()};
}

std::vector<CampaignWorld> generatedWorlds(const YamlValue& value) {
  YamlMap map = value.asMap();
  const YamlValue kind_value = map.required("kind");
  const std::optional<worldgen::WorldKind> kind = worldgen::worldKindFromString(kind_value.asString());
  if (!kind) kind_value.fail("expected forest, walls, aisles or room");
  const YamlValue first_value = map.required("first_seed");
  const std::int64_t first = first_value.asInt64();
  if (first < 0) first_value.fail("expected a seed >= 0");
  const YamlValue count_value = map.required("count");
  const std::int64_t count = count_value.asInt64();
  if (count < 1 || count > 10000) count_value.fail("expected a count in 1..10000");
  // The last seed must fit a scenario's seed (an int64, as `seeds` are): first + k overflowed.
  if (first > std::numeric_limits<std::int64_t>::max() - (count - 1)) {
    first_value.fail(fmt::format("expected first_seed + count - 1 <= {}", std::numeric_limits<std::int64_t>::max()));
  }
  worldgen::GeneratorOptions options;
  options.kind = *kind;
  std::tie(options.min_speed, options.max_speed) = range(map, "speed", {options.min_speed, options.max_speed});
  std::tie(options.min_height, options.max_height) = range(map, "height", {options.min_height, options.max_height});
  map.finish();
  std::string error;
  if (!options.isValid(&error)) value.fail(error);
  std::vector<CampaignWorld> worlds;
  for (std::int64_t k = 0; k < count; ++k) {
    options.seed = static_cast<std::uint64_t>(first + k);
    CampaignWorld world;
    world.name = fmt::format("{}_{:03d}", worldgen::toString(*kind), options.seed);
    world.group = worldgen::toString(*kind);
    world.generate = options;
    worlds.push_back(std::move(world));
  }
  return worlds;
}

CampaignWorld scenarioWorld(const YamlValue& value, const std::string& base_dir) {
  const std::string text = value.asString();
  const std::string path = resolvedPath(text, base_dir);
  std::error_code error;
  const bool is_file = std::filesystem::exists(path, error);
  const std::vector<std::string> builtins = scenario::builtinScenarioNames();
  if (!is_file && std::find(builtins.begin(), builtins.end(), text) == builtins.end()) {
    value.fail(fmt::format("expected a scenario file (relative to the campaign file) or a built-in name; '{}' is "
                           "neither",
                           text));
  }
  CampaignWorld world;
  world.scenario = is_file ? path : text;
  // The name from the file, so that a report groups by what the scenario calls itself.
  try {
    world.name = scenario::resolveScenario(world.scenario).name;
  } catch (const common::InputError& bad) {
    value.fail(bad.what());
  }
  if (!isPlainName(world.name)) value.fail(fmt::format("the scenario's name '{}' cannot name a folder", world.name));
  world.group = world.name;
  return world;
}

std::vector<CampaignWorld> readWorlds(const YamlValue& value, const std::string& base_dir) {
  std::vector<CampaignWorld> worlds;
  for (const YamlValue& entry : value.asSequence()) {
    YamlMap map = entry.asMap();
    const std::optional<YamlValue> generate = map.optional("generate");
    const std::optional<YamlValue> scenario_value = map.optional("scenario");
    if (generate.has_value() == scenario_value.has_value()) entry.fail("expected one of 'generate' or 'scenario'");
    map.finish();
    if (generate) {
      for (CampaignWorld& world : generatedWorlds(*generate)) worlds.push_back(std::move(world));
    } else {
      worlds.push_back(scenarioWorld(*scenario_value, base_dir));
    }
  }
  if (worlds.empty()) value.fail("expected at least one world");
  std::set<std::string> names;
  for (const CampaignWorld& world : worlds) {
    if (!names.insert(world.name).second) value.fail(fmt::format("world '{}' is listed twice", world.name));
  }
  return worlds;
}

std::vector<CampaignVariant> readVariants(const YamlValue& value, const std::string& base_dir) {
  std::vector<CampaignVariant> variants;
  std::set<std::string> names;
  for (const YamlValue& entry : value.asSequence()) {
    YamlMap map = entry.asMap();
    CampaignVariant variant;
    const YamlValue name = map.required("name");
    variant.name = plainName(name);
    if (!names.insert(variant.name).second) name.fail("this variant name is used twice");
    if (const std::optional<YamlValue> binary = map.optional("binary")) {
      variant.binary = resolvedPath(binary->asString(), base_dir);
    }
    if (const std::optional<YamlValue> args = map.optional("args")) {
      for (const YamlValue& arg : args->asSequence()) variant.args.push_back(arg.asString());
    }
    map.finish();
    for (const std::string& arg : variant.args) {
      if (arg == "--out" || arg == "--seed") entry.fail("args: the campaign sets --out and --seed itself");
    }
    variants.push_back(std::move(variant));
  }
  if (variants.empty()) value.fail("expected at least one variant");
  return variants;
}

std::vector<CampaignFaultSet> readFaultSets(const YamlValue& value, const std::string& base_dir) {
  std::vector<CampaignFaultSet> sets;
  std::set<std::string> names;
  for (const YamlValue& entry : value.asSequence()) {
    YamlMap map = entry.asMap();
    CampaignFaultSet set;
    const YamlValue name = map.required("name");
    set.name = plainName(name);
    if (!names.insert(set.name).second) name.fail("this fault set's name is used twice");
    const std::optional<YamlValue> inline_faults = map.optional("faults");
    const std::optional<YamlValue> file = map.optional("file");
    if (inline_faults && file) entry.fail("expected 'faults' or 'file', not both");
    if (inline_faults) set.faults = scenario::readFaults(*inline_faults);
    if (file) set.faults = scenario::loadFaultsFile(resolvedPath(file->asString(), base_dir));
    map.finish();
    sets.push_back(std::move(set));
  }
  if (sets.empty()) value.fail("expected at least one fault set (or no 'faults' key)");
  return sets;
}

}  // namespace

CampaignSpec parseCampaignSpec(const std::string& text, const std::string& source, const std::string& base_dir) {
  YamlMap root = common::parseYamlDocument(text, source);
  CampaignSpec spec;
  spec.name = plainName(root.required("name"));
  if (const std::optional<YamlValue> limit = root.optional("time_limit")) {
    spec.time_limit_s = limit->asDouble();
    if (!(spec.time_limit_s > 0.0 && spec.time_limit_s <= 86400.0)) limit->fail("expected seconds in (0, 86400]");
  }
  if (const std::optional<YamlValue> plots = root.optional("plots")) spec.plots = plots->asBool();
  if (const std::optional<YamlValue> replays = root.optional("replays")) spec.replays = replays->asBool();
  spec.worlds = readWorlds(root.required("worlds"), base_dir);
  if (const std::optional<YamlValue> seeds = root.optional("seeds")) {
    std::set<std::uint64_t> seen;
    for (const YamlValue& seed : seeds->asSequence()) {
      const std::int64_t value = seed.asInt64();
      if (value < 0) seed.fail("expected a seed >= 0");
      if (!seen.insert(static_cast<std::uint64_t>(value)).second) seed.fail("this seed is listed twice");
      spec.seeds.push_back(static_cast<std::uint64_t>(value));
    }
    if (spec.seeds.empty()) seeds->fail("expected at least one seed (or no 'seeds' key: each world's own)");
  }
  if (const std::optional<YamlValue> variants = root.optional("variants")) {
    spec.variants = readVariants(*variants, base_dir);
  } else {
    spec.variants = {CampaignVariant{"default", std::nullopt, {}}};
  }
  if (const std::optional<YamlValue> faults = root.optional("faults")) {
    spec.fault_sets = readFaultSets(*faults, base_dir);
    for (const CampaignVariant& variant : spec.variants) {
      if (std::find(variant.args.begin(), variant.args.end(), "--faults") != variant.args.end()) {
        faults->fail(fmt::format("variant '{}' sets --faults itself; the fault sets are the campaign's", variant.name));
      }
    }
  }
  root.finish();
  return spec;
}

CampaignSpec loadCampaignSpecFile(const std::string& path) {
  const std::string text = common::readFile(path, 1 << 20);
  const std::filesystem::path base = std::filesystem::absolute(path).parent_path();
  return parseCampaignSpec(text, path, base.string());
}

std::vector<PlannedRun> planRuns(const CampaignSpec& spec) {
  std::vector<PlannedRun> runs;
  // Without a fault axis, one pass with no fault set (the IDs keep their older form).
  std::vector<std::optional<std::size_t>> fault_sets = {std::nullopt};
  if (!spec.fault_sets.empty()) {
    fault_sets.clear();
    for (std::size_t f = 0; f < spec.fault_sets.size(); ++f) fault_sets.emplace_back(f);
  }
  for (std::size_t w = 0; w < spec.worlds.size(); ++w) {
    for (std::size_t v = 0; v < spec.variants.size(); ++v) {
      for (const std::optional<std::size_t>& f : fault_sets) {
        std::string base = spec.worlds[w].name + "." + spec.variants[v].name;
        if (f) base += "." + spec.fault_sets[*f].name;
        if (spec.seeds.empty()) {
          runs.push_back({base, w, v, f, std::nullopt});
          continue;
        }
        for (std::uint64_t seed : spec.seeds) runs.push_back({fmt::format("{}.s{}", base, seed), w, v, f, seed});
      }
    }
  }
  return runs;
}

}  // namespace quadtrack::campaign
