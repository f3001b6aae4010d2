// The report: the runs' model (report/model.h), its renderers (report/render.h), the cost rows
// (parameter counts from each run's meta.yaml; networks are built only for runs without one)
// and the plotter call.
#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "algos/algorithm.h"
#include "config/yaml_reader.h"
#include "core/error.h"
#include "core/strings.h"
#include "envs/observation.h"
#include "envs/registry.h"
#include "report/format.h"
#include "report/model.h"
#include "report/render.h"
#include "train/run_dir.h"

namespace caerl::report {

namespace fs = std::filesystem;

namespace {

// per cell (observation model x env x group, in table order): parameter counts of its networks
// and the finished runs' pooled rates
std::vector<CostRow> cost_rows(const Model& m) {
  std::vector<CostRow> rows;
  for (const auto& obs : m.obs_models) {
    for (const auto& e : m.envs) {
      for (const auto& g : m.groups) {
        const Cell* c = m.cell(obs, e, g);
        if (c == nullptr) continue;
        const RunRecord& first = c->done.empty() ? *c->partial.front() : *c->done.front();
        // the counts the trainer wrote (meta.yaml); runs from before it: the networks built here
        train::MetaFile meta;
        if (!train::read_meta(first.dir, meta)) {
          const config::RunConfig cfg = config::load_saved_run_config(first.config_path);
          const auto& spec = envs::env_spec(cfg.env.id);
          const auto model = envs::ObsModel::parse(cfg.env.obs, spec);
          const auto p = algos::make_algorithm(cfg, {model.dim(), spec.act_dim})->params();
          meta = {p.paper_rule, p.total};
        }
        CostRow row{e, obs, g, static_cast<long long>(meta.params_paper_rule),
                    static_cast<long long>(meta.params_total)};
        // pooled over the finished runs that have the figures: total steps over total seconds (a
        // mean of rates would weigh a short session like a long one); 0 when none has them
        double steps = 0.0, wall = 0.0, cpu_steps = 0.0, cpu_s = 0.0;
        double lo = INFINITY, hi = 0.0;
        for (const auto* r : c->done) {
          if (r->timing_steps > 0 && r->timing_wall_s > 0) {
            steps += r->timing_steps;
            wall += r->timing_wall_s;
            lo = std::min(lo, r->timing_steps / r->timing_wall_s);
            hi = std::max(hi, r->timing_steps / r->timing_wall_s);
          }
          if (r->timing_steps > 0 && r->timing_cpu_s > 0) {
            cpu_steps += r->timing_steps;
            cpu_s += r->timing_cpu_s;
          }
        }
        row.steps_per_s = wall > 0 ? steps / wall : 0.0;
        row.steps_per_s_min = lo;
        row.steps_per_s_max = hi;
        row.cpu_s_per_step = cpu_steps > 0 ? cpu_s / cpu_steps : 0.0;
        rows.push_back(row);
      }
    }
  }
  return rows;
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

std::vector<std::string> write_report(const ReportOptions& o) {
  const Model m = build_model(o.runs_dir, o.final_fraction, o.score);
  const fs::path out = o.out_dir.empty() ? fs::path(o.runs_dir) / "report" : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  CAERL_CHECK(!ec, out.string(), ": cannot create the report directory (", ec.message(), ")");
  std::vector<std::string> written = {(out / "results.md").string(), (out / "results.tex").string(),
                                      (out / "results.txt").string()};

  std::string md = results_markdown(m);
  const auto costs = cost_rows(m);
  md += cost_markdown(costs);
  write_text(out / "cost.csv", cost_csv(costs));
  written.push_back((out / "cost.csv").string());

  const RunsOutput runs = render_runs(m);
  md += runs.markdown;
  for (const auto& [obs, text] : runs.curves) {
    const fs::path p = out / ("curves_" + obs + ".csv");
    write_text(p, text);
    written.push_back(p.string());
  }
  write_text(out / "runs.csv", runs.runs_csv);
  written.push_back((out / "runs.csv").string());

  // the figures
  md += "\n## Learning curves\n\n";
  for (const auto& obs : m.obs_models) {
    const std::string csv = (out / ("curves_" + obs + ".csv")).string();
    const std::string png = (out / ("curves_" + obs + ".png")).string();
    const std::string cmd = shell_quote(o.python) + " " + shell_quote(o.plot_script) + " " + shell_quote(csv) +
                            " --out " + shell_quote(png) + " --smooth " + std::to_string(o.smooth) + " --title " +
                            shell_quote("Observation: " + obs) + " --ylabel 'average return (evaluation)'";
    bool drawn = false;
    if (o.plots) {
      if (!fs::exists(o.python) || !fs::exists(o.plot_script)) {
        std::fprintf(stderr,
                     "caerl report: cannot draw %s: %s or %s is missing (./scripts/setup.sh installs "
                     "python3-matplotlib); draw it later with: %s\n",
                     png.c_str(), o.python.c_str(), o.plot_script.c_str(), cmd.c_str());
      } else {
        const int rc = std::system((cmd + " >/dev/null").c_str());
        drawn = rc == 0;
        if (!drawn) std::fprintf(stderr, "caerl report: the plotter failed (%d): %s\n", rc, cmd.c_str());
      }
    }
    if (drawn) {
      written.push_back(png);
      md += "![" + obs + "](" + fs::path(png).filename().string() + ")\n\n";
    } else {
      md += "(not drawn; `" + cmd + "`)\n\n";
    }
  }

  write_text(out / "results.md", md);
  write_text(out / "results.tex", results_latex(m));
  write_text(out / "results.txt", results_text(m));
  CAERL_CHECK(!o.strict || m.unreadable.empty(), m.unreadable.size(), " run(s) could not be read (listed above and in ",
              (out / "results.md").string(), "); --strict makes that an error");
  return written;
}

}  // namespace caerl::report
