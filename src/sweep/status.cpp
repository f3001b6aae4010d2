// The status of runs read back from their directories, the conflict rules between a sweep and
// the runs already on disk, and the terminal table of a sweep's runs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <pwd.h>
#include <set>
#include <signal.h>
#include <sstream>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "config/yaml_reader.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/read_file.h"
#include "core/strings.h"
#include "sweep/runner.h"
#include "train/run_lock.h"

namespace caerl::sweep {

namespace fs = std::filesystem;

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  CAERL_CHECK(!ec, "cannot find this executable (/proc/self/exe): ", ec.message());
  return p.string();
}

void check_no_conflicts(const Sweep& s, const std::string& root) {
  std::string all;
  int n = 0;
  for (const Run& r : s.runs) {
    const std::string c = config_conflict(run_dir(root, r), r.config);
    if (c.empty()) continue;
    all += "\n  " + c;
    ++n;
  }
  CAERL_CHECK(n == 0, s.file, ": ", n, " run director", n == 1 ? "y" : "ies", " under ", root,
              " hold runs of another config (the sweep file or --set changed since they ran); "
              "nothing was started. Use another --out, or restore the settings they ran with:",
              all);
}

namespace {

std::string pad(const std::string& s, std::size_t w, bool right = false) {
  if (s.size() >= w) return s;
  return right ? std::string(w - s.size(), ' ') + s : s + std::string(w - s.size(), ' ');
}

}  // namespace

std::string format_status_table(const Sweep& s, const std::vector<RunStatus>& st,
                                const std::vector<std::string>& extra) {
  std::size_t wname = 3;
  for (const Run& r : s.runs) wname = std::max(wname, r.name.size());
  std::vector<std::string> states(st.size());
  std::size_t wstate = 5;
  for (std::size_t i = 0; i < st.size(); ++i) {
    states[i] = i < extra.size() && !extra[i].empty() ? extra[i] : st[i].state;
    wstate = std::max(wstate, states[i].size());
  }
  std::ostringstream os;
  os << pad("run", wname) << "  " << pad("state", wstate) << "  " << pad("step", 21, true) << "  "
     << pad("steps/s", 8, true) << "  " << pad("last eval", 10, true) << "  " << pad("ETA", 8, true) << "\n";
  for (std::size_t i = 0; i < st.size(); ++i) {
    const RunStatus& r = st[i];
    const bool live = r.state == "running";
    const std::string step = with_commas(r.step) + "/" + with_commas(r.total_steps);
    const std::string sps = live && r.steps_per_s > 0 ? format_fixed(r.steps_per_s, 1) : "-";
    const std::string eval = r.last_eval_step >= 0 ? format_fixed(r.last_eval_return, 1) : "-";
    std::string eta = "-";
    if (live && r.steps_per_s > 0) {
      eta = format_duration(static_cast<double>(r.total_steps - r.step) / r.steps_per_s);
    }
    os << pad(s.runs[i].name, wname) << "  " << pad(states[i], wstate) << "  " << pad(step, 21, true) << "  "
       << pad(sps, 8, true) << "  " << pad(eval, 10, true) << "  " << pad(eta, 8, true) << "\n";
  }
  return os.str();
}

}  // namespace caerl::sweep
