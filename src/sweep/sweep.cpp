// Sweep expansion: the file's tree minus `sweep:` is the base config; each run is the base with
// its axis values merged in (located at the sweep file's lines, so a bad value is reported
// there), then --set, the preset, the typed read and the budget.
#include "sweep/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "config/yaml_reader.h"
#include "config/yaml_tree.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/error.h"
#include "core/strings.h"

namespace caerl::sweep {

namespace fs = std::filesystem;
using config::detail::Diagnostics;
using config::detail::Tree;

namespace {

// one value of an axis: the keys it sets (a key axis sets one) and its label in run names
struct Assignment {
  std::string key;        // "algo.name"
  config::Source key_at;  // where the key is written (unknown keys are reported there)
  Tree value;
};

struct AxisValue {
  std::vector<Assignment> sets;
  std::string label;  // "" = derived
  config::Source where;
};

struct Axis {
  std::string name;
  bool bundle = false;
  std::vector<AxisValue> values;
  bool in_name = true;  // false: env.id / algo.name already tell its values apart
};

std::string scalar_text(const Tree& t) {
  if (t.kind == Tree::Kind::kScalar) return t.text;
  if (t.kind == Tree::Kind::kList) {
    std::vector<std::string> parts;
    for (const auto& i : t.items) parts.push_back(scalar_text(i));
    return join(parts, "-");
  }
  return t.kind == Tree::Kind::kNull ? "auto" : "map";
}

// letters, digits, '.', '_' and '-' survive in file names; everything else becomes '_'
std::string file_safe(const std::string& s) {
  std::string out;
  for (char ch : s) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' ||
                    ch == '_' || ch == '-';
    out += ok ? ch : '_';
  }
  return out;
}

std::string last_segment(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

bool names_env_or_algo(const std::string& key) { return key == "env.id" || key == "algo.name"; }

// "algo.history" and "algo.history", or "algo" and "algo.history": setting one sets (part of) the other
bool overlaps(const std::string& a, const std::string& b) {
  const auto under = [](const std::string& x, const std::string& parent) {
    return x.size() > parent.size() && x.compare(0, parent.size(), parent) == 0 && x[parent.size()] == '.';
  };
  return a == b || under(a, b) || under(b, a);
}

// A key set by two axes, or by an axis and --set, would make a run's name carry a value the run
// does not have (the later assignment wins silently): refuse both where the names show the axis
// (or the key is env.id / algo.name). Elsewhere (--set train.critic_threads=1 over a bundle that
// also picks the algorithm) it only changes how the runs are resourced; a clash that makes two
// runs equal is caught after the expansion either way.
// returns the --set that overrides an axis, if one does (the runs it makes alike are reported
// after it)
std::optional<config::Source> check_axis_keys(const std::vector<Axis>& axes, const std::vector<std::string>& sets,
                                              Diagnostics& d) {
  std::optional<config::Source> overriding;
  std::vector<std::string> set_keys;  // "" for a --set without '=' (the reader reports it)
  for (const auto& set : sets) {
    set_keys.push_back(config::detail::set_key(set));
    // every run's seed comes from sweep.seeds (and is in its name): --set seed=N would misname them
    if (set_keys.back() == "seed") {
      d.add(config::Source{"--set " + set}, "seed",
            "a sweep's seeds are sweep.seeds (each run's name ends in "
            "its seed); list them there, or pick runs with --only '*__s1'");
    }
  }
  for (std::size_t a = 0; a < axes.size(); ++a) {
    std::set<std::string> reported;
    for (const auto& v : axes[a].values) {
      for (const auto& as : v.sets) {
        if (!reported.insert(as.key).second) continue;
        const bool named = axes[a].in_name || names_env_or_algo(as.key);
        for (std::size_t b = 0; b < a; ++b) {
          const auto& other = axes[b].values;
          const bool clash = std::any_of(other.begin(), other.end(), [&](const AxisValue& w) {
            return std::any_of(w.sets.begin(), w.sets.end(),
                               [&](const Assignment& x) { return overlaps(x.key, as.key); });
          });
          if (clash && (named || axes[b].in_name)) {
            d.add(as.key_at, "sweep.axes." + axes[a].name,
                  "'" + as.key + "' is also set by the axis '" + axes[b].name +
                      "': a run would take this axis's value and carry both in its name; put the "
                      "two on one bundle axis or drop one");
          }
        }
        for (std::size_t i = 0; i < sets.size(); ++i) {
          if (named && !set_keys[i].empty() && overlaps(set_keys[i], as.key)) {
            if (!overriding) overriding = config::Source{"--set " + sets[i]};
            d.add(config::Source{"--set " + sets[i]}, set_keys[i],
                  "overrides the axis '" + axes[a].name +
                      "' in every run (its run names would carry values "
                      "the runs do not have); drop the --set or the axis");
          }
        }
      }
    }
  }
  return overriding;
}

void parse_seeds(const Tree& t, Diagnostics& d, std::vector<std::int64_t>& seeds) {
  std::string note;
  std::int64_t n = 0;
  if (t.kind == Tree::Kind::kScalar && config::detail::parse_scalar(t, n, note)) {
    if (n < 1 || n > 10000) {
      d.add(t.where, "sweep.seeds", "expected a seed count in [1, 10000] or a list of seeds, got " + t.describe());
      return;
    }
    for (std::int64_t s = 0; s < n; ++s) seeds.push_back(s);
    return;
  }
  if (t.kind != Tree::Kind::kList || t.items.empty()) {
    d.add(t.where, "sweep.seeds",
          "expected a count (5 = seeds 0..4) or a non-empty list of seeds, got " + t.describe());
    return;
  }
  std::set<std::int64_t> seen;
  for (std::size_t i = 0; i < t.items.size(); ++i) {
    const Tree& item = t.items[i];
    const std::string path = "sweep.seeds[" + std::to_string(i) + "]";
    std::int64_t s = 0;
    if (!config::detail::parse_scalar(item, s, note) || s < 0) {
      d.add(item.where, path, "expected a seed (an integer >= 0), got " + item.describe());
      continue;
    }
    if (!seen.insert(s).second) {
      d.add(item.where, path, "seed " + std::to_string(s) + " is listed twice");
      continue;
    }
    seeds.push_back(s);
  }
}

void parse_axes(const Tree& t, Diagnostics& d, std::vector<Axis>& axes) {
  if (t.kind != Tree::Kind::kMap) {
    d.add(t.where, "sweep.axes",
          "expected a map of axes (key: [values] or name: [{key: value, ...}]), got " + t.describe());
    return;
  }
  for (const auto& e : t.entries) {
    const std::string path = "sweep.axes." + e.key;
    if (e.key == "seed") {
      d.add(e.key_at, path, "seeds are not an axis: list them under sweep.seeds");
      continue;
    }
    if (e.value.kind != Tree::Kind::kList || e.value.items.empty()) {
      d.add(e.value.where, path, "expected a non-empty list of values, got " + e.value.describe());
      continue;
    }
    Axis axis;
    axis.name = e.key;
    const bool any_map = std::any_of(e.value.items.begin(), e.value.items.end(),
                                     [](const Tree& i) { return i.kind == Tree::Kind::kMap; });
    axis.bundle = any_map;
    std::set<std::string> labels;  // the assignments of each value, to catch repeats
    for (std::size_t i = 0; i < e.value.items.size(); ++i) {
      const Tree& item = e.value.items[i];
      const std::string ipath = path + "[" + std::to_string(i) + "]";
      AxisValue v;
      v.where = item.where;
      if (axis.bundle) {
        if (item.kind != Tree::Kind::kMap || item.entries.empty()) {
          d.add(item.where, ipath,
                "a bundle axis takes maps of key paths, e.g. {env.id: Ant-v4, train.total_steps: "
                "1000000}; got " +
                    item.describe());
          continue;
        }
        std::vector<std::string> auto_label;
        for (const auto& kv : item.entries) {
          if (kv.key == "label") {
            if (kv.value.kind != Tree::Kind::kScalar || kv.value.text.empty()) {
              d.add(kv.value.where, ipath + ".label", "expected a name, got " + kv.value.describe());
            } else {
              v.label = file_safe(kv.value.text);
            }
            continue;
          }
          if (kv.key == "seed") {
            d.add(kv.key_at, ipath + ".seed", "seeds are not an axis: list them under sweep.seeds");
            continue;
          }
          // `algo: [{tau: 0.01}, ...]` reads as a bundle of top-level keys: say what was meant
          static const std::set<std::string> kSections = {"env", "algo", "buffer", "train", "eval"};
          static const std::set<std::string> kTopLevel = {"experiment", "include"};
          if (kSections.count(e.key) && kv.key.find('.') == std::string::npos && !kSections.count(kv.key) &&
              !kTopLevel.count(kv.key)) {
            d.add(kv.key_at, ipath + "." + kv.key,
                  "a list of maps is a bundle axis, whose keys are full key paths: did you mean '" + e.key + "." +
                      kv.key + "' (as `" + e.key + "." + kv.key + ": [...]`, or in a bundle)?");
            continue;
          }
          v.sets.push_back({kv.key, kv.key_at, kv.value});
          if (!names_env_or_algo(kv.key)) {
            auto_label.push_back(last_segment(kv.key) + "-" + scalar_text(kv.value));
          }
        }
        if (v.label.empty()) v.label = file_safe(join(auto_label, "_"));
      } else {
        v.sets.push_back({e.key, e.key_at, item});
        v.label = file_safe(last_segment(e.key) + "-" + scalar_text(item));
      }
      std::string signature;
      for (const auto& as : v.sets) signature += as.key + "=" + scalar_text(as.value) + ";";
      if (!labels.insert(signature).second) {
        d.add(item.where, ipath, "this value is listed twice on the axis");
        continue;
      }
      axis.values.push_back(std::move(v));
    }
    // an axis needs no label in run names when env.id / algo.name tell its values apart
    std::set<std::string> keys_seen;
    bool covered = true;
    for (const auto& v : axis.values) {
      std::string id;
      for (const auto& a : v.sets) {
        if (names_env_or_algo(a.key)) id += a.key + "=" + scalar_text(a.value) + ";";
      }
      covered = covered && !id.empty() && keys_seen.insert(id).second;
    }
    axis.in_name = !covered;
    axes.push_back(std::move(axis));
  }
}

std::int64_t scaled(std::int64_t v, double f) {
  const double x = static_cast<double>(v) * f;
  // 2^62: beyond it llround is undefined (a --budget of 1e20 gave 1-step runs)
  CAERL_CHECK(std::isfinite(x) && x < 4.6e18, "--budget ", f, ": scales a step count of ", v,
              " beyond what a run can count (", x, " steps)");
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(x)));
}

}  // namespace

Sweep load_sweep(const std::string& path, const ExpandOptions& options) {
  Diagnostics d;
  Tree root = config::detail::compose_file(path, d);
  d.throw_if_any();

  Sweep sweep;
  sweep.file = path;
  std::vector<std::int64_t> seeds;
  std::vector<Axis> axes;

  // take `sweep:` out of the tree: what remains is the base config of every run
  Tree section;
  bool have_section = false;
  for (auto it = root.entries.begin(); it != root.entries.end(); ++it) {
    if (it->key != "sweep") continue;
    section = std::move(it->value);
    root.entries.erase(it);
    have_section = true;
    break;
  }
  if (!have_section || section.kind != Tree::Kind::kMap) {
    d.add(have_section ? section.where : config::Source{path, 0, 0}, "sweep",
          "a sweep file needs a `sweep:` map with seeds (and usually axes); see docs/experiments.md");
    d.throw_if_any();
  }
  bool have_seeds = false;
  for (const auto& e : section.entries) {
    if (e.key == "seeds") {
      parse_seeds(e.value, d, seeds);
      have_seeds = true;
    } else if (e.key == "axes") {
      parse_axes(e.value, d, axes);
    } else if (e.key == "slurm") {
      if (e.value.kind != Tree::Kind::kMap) {
        d.add(e.value.where, "sweep.slurm", "expected a map of keys, got " + e.value.describe());
        continue;
      }
      config::detail::Reader r(e.value, "sweep.slurm.", d);
      sweep.slurm.visit(r);
      r.reject_unknown({});
    } else {
      d.add(e.key_at, "sweep." + e.key,
            "unknown key '" + e.key + "'; " + did_you_mean(e.key, {"seeds", "axes", "slurm"}));
    }
  }
  const std::optional<config::Source> overriding = check_axis_keys(axes, options.sets, d);
  if (!have_seeds) d.add(section.where, "sweep.seeds", "missing: list the seeds, e.g. seeds: [0, 1, 2]");
  if (!(options.budget > 0.0) || !std::isfinite(options.budget)) {
    d.add(config::Source{"--budget"}, "", "expected a factor > 0, got " + std::to_string(options.budget));
  }
  // expand even after problems in the sweep section, so that every problem shows at once
  if (seeds.empty()) seeds.push_back(0);
  // the product's size first: a mistaken count would expand for minutes (~1 ms a run) and then
  // write a config file per run
  constexpr double kMaxRuns = 10'000;
  double product = static_cast<double>(seeds.size());
  std::string factors = std::to_string(seeds.size()) + " seeds";
  for (const auto& axis : axes) {
    product *= static_cast<double>(axis.values.size());
    factors += " x " + std::to_string(axis.values.size()) + " (" + axis.name + ")";
  }
  if (product > kMaxRuns) {
    d.add(section.where, "sweep",
          "expands to " + factors + " = " + config::format_double(product) +
              " runs, more than 10000: split it into several sweep files");
    d.throw_if_any();
  }

  // the cartesian product, the first axis outermost, seeds innermost
  std::vector<std::size_t> index(axes.size(), 0);
  std::map<std::string, std::string> names;     // name -> its assignments, for duplicate reports
  std::map<std::string, std::string> resolved;  // resolved config -> the run it is, to catch twins
  std::vector<std::string> twins;               // "'A' and 'B'" for each run that repeats another
  for (bool done = false; !done;) {
    for (std::int64_t seed : seeds) {
      Tree t = root;
      Run run;
      run.seed = seed;
      std::vector<std::string> labels;
      bool ok = true;
      for (std::size_t a = 0; a < axes.size(); ++a) {
        const AxisValue& v = axes[a].values[index[a]];
        for (const auto& as : v.sets) {
          ok = config::detail::set_value(t, as.key, as.value, as.key_at, d) && ok;
          run.assignments.push_back(as.key + "=" + scalar_text(as.value));
        }
        if (axes[a].in_name && !v.label.empty()) labels.push_back(v.label);
      }
      config::detail::set_value(
          t, "seed",
          [&] {
            Tree s;
            s.kind = Tree::Kind::kScalar;
            s.text = std::to_string(seed);
            s.where = section.where;
            return s;
          }(),
          section.where, d);
      if (!ok || !config::detail::finish_run_config(std::move(t), options.sets, d, run.config)) {
        continue;
      }
      config::RunConfig& c = run.config;
      if (options.budget != 1.0) {
        c.train.total_steps = scaled(c.train.total_steps, options.budget);
        if (c.train.start_steps)
          c.train.start_steps = std::min(scaled(*c.train.start_steps, options.budget), c.train.total_steps);
        c.train.checkpoint_every = scaled(c.train.checkpoint_every, options.budget);
        c.train.log_every = scaled(c.train.log_every, options.budget);
        c.eval.every = scaled(c.eval.every, options.budget);
      }
      run.group = c.algo.name;
      for (const auto& l : labels) run.group += "__" + l;
      run.name = file_safe(c.env.id) + "__" + run.group + "__s" + std::to_string(seed);
      const std::string what = run.assignments.empty() ? "(no axes)" : join(run.assignments, ", ");
      if (auto [it, fresh] = names.emplace(run.name, what); !fresh) {
        d.add(section.where, "sweep.axes",
              "two runs get the name '" + run.name + "' (" + it->second + " and " + what +
                  "): give the bundle values distinct `label:`s");
        continue;
      }
      if (auto [it, fresh] = resolved.emplace(config::to_yaml(c, false), run.name); !fresh) {
        twins.push_back("'" + it->second + "' and '" + run.name + "'");
        continue;
      }
      if (sweep.experiment.empty()) sweep.experiment = c.experiment;
      sweep.runs.push_back(std::move(run));
    }
    // next combination (an odometer, the last axis fastest)
    done = true;
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].values.size()) {
        done = false;
        break;
      }
      index[a] = 0;
    }
  }
  // one line for all runs that repeat another (a --set over an axis makes every value of the
  // axis alike: its one error, not a line per run, is what the user needs to read)
  if (!twins.empty()) {
    // after the --set that made them alike, when one did: the cause is read first
    d.add(overriding ? *overriding : section.where, "sweep.axes",
          "the runs " + twins.front() +
              " resolve to the same config (one value written two ways, e.g. 0.01 and 0.010, or a "
              "bundle setting what another leaves at that value): the same run twice" +
              (twins.size() > 1 ? "; so do " + std::to_string(twins.size() - 1) + " more pairs of runs" : ""));
  }
  d.throw_if_any();
  if (!options.only.empty()) {
    std::vector<Run> kept;
    std::vector<bool> used(options.only.size(), false);
    // for the error below (the runs are moved into `kept` as they match)
    const std::string example = sweep.runs.empty() ? std::string("?") : sweep.runs.front().name;
    for (Run& r : sweep.runs) {
      bool keep = false;
      for (std::size_t i = 0; i < options.only.size(); ++i) {
        if (::fnmatch(options.only[i].c_str(), r.name.c_str(), 0) == 0) keep = used[i] = true;
      }
      if (keep) kept.push_back(std::move(r));
    }
    for (std::size_t i = 0; i < options.only.size(); ++i) {
      CAERL_CHECK(used[i], path, ": --only '", options.only[i], "' matches none of the ", sweep.runs.size(),
                  " runs (names look like ", example, ")");
    }
    sweep.runs = std::move(kept);
  }
  return sweep;
}

std::string run_dir(const std::string& root, const Run& run) { return (fs::path(root) / run.name).string(); }
std::string config_path(const std::string& root, const Run& run) {
  return (fs::path(root) / "configs" / (run.name + ".yaml")).string();
}
std::string log_path(const std::string& root, const Run& run) {
  return (fs::path(root) / "logs" / (run.name + ".out")).string();
}

std::string default_root(const Sweep& s) { return (fs::path("runs") / s.experiment).string(); }

void write_configs(const Sweep& s, const std::string& root) {
  std::error_code ec;
  fs::create_directories(fs::path(root) / "configs", ec);
  CAERL_CHECK(!ec, root, ": cannot create the sweep directory: ", ec.message());
  for (const Run& r : s.runs) {
    write_file_atomically(config_path(root, r), "# resolved by `caerl sweep " + s.file + "`: run " + r.name + "\n" +
                                                    config::to_yaml(r.config, false));
  }
  std::ostringstream m;
  m << "# what `caerl sweep` expanded (rewritten by every invocation)\nfile: " << s.file
    << "\nexperiment: " << s.experiment << "\nruns:\n";
  for (const Run& r : s.runs) {
    m << "  - name: " << r.name << "\n    group: " << r.group << "\n    seed: " << r.seed
      << "\n    env: " << r.config.env.id << "\n    obs: \"" << r.config.env.obs
      << "\"\n    total_steps: " << r.config.train.total_steps << "\n";
  }
  write_file_atomically((fs::path(root) / "sweep.yaml").string(), m.str());
}

std::string plan_id(const config::RunConfig& cfg) {
  const std::string text = config::to_yaml(cfg, false);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(text.data(), text.size())));
  return hex;
}

}  // namespace caerl::sweep
