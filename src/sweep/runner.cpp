// The local backend (child processes, one `caerl train` per run), the Slurm backend (a job-array
// script) and the status of runs read back from their directories.
#include "sweep/runner.h"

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
#include "train/run_lock.h"

namespace caerl::sweep {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  CAERL_CHECK(!ec, "cannot find this executable (/proc/self/exe): ", ec.message());
  return p.string();
}

RunStatus read_status(const std::string& run_dir, std::int64_t configured_total_steps, bool lock_is_ours) {
  RunStatus s;
  s.total_steps = configured_total_steps;
  const std::string path = run_dir + "/status.yaml";
  std::string trainer_state;
  const auto bad = [&](int line, const std::string& key, const std::string& what, const std::string& value) {
    if (s.problem.empty()) {
      s.problem =
          path + ":" + std::to_string(line) + ": " + key + ": expected " + what + ", got '" + printable(value) + "'";
    }
  };
  // no status.yaml: the run has not started. One that is there is the trainer's (written
  // atomically): anything else in it (empty, binary, a bare scalar) makes the run unreadable
  std::optional<std::string> text;
  try {
    text = read_file_if_exists(path, "", 1 << 20);
  } catch (const Error& e) {
    s.problem = e.what();
  }
  if (text) {
    std::istringstream f(*text);
    std::string line;
    int n = 1;
    if (text->find('\0') != std::string::npos) s.problem = path + ": holds NUL bytes: not a status file";
    for (; s.problem.empty() && std::getline(f, line); ++n) {
      const auto colon = line.find(':');
      if (colon == std::string::npos) {
        if (!trim(line).empty() && trim(line)[0] != '#') {
          s.problem = path + ":" + std::to_string(n) + ": expected 'key: value', got '" + printable(line) + "'";
        }
        continue;
      }
      const std::string key = trim(line.substr(0, colon));
      const std::string value = trim(line.substr(colon + 1));
      std::int64_t i = 0;
      double x = 0.0;
      if (key == "state") {
        trainer_state = value;
        if (value != "running" && value != "finished" && value != "interrupted" && value != "failed") {
          bad(n, key, "running, finished, interrupted or failed", value);
        }
      } else if (key == "step" || key == "last_eval_step") {
        if (!parse_int(value, i) || i < (key == "step" ? 0 : -1)) {
          bad(n, key, "a step count", value);
        } else {
          (key == "step" ? s.step : s.last_eval_step) = i;
        }
      } else if (key == "steps_per_s" || key == "last_eval_return") {
        // the trainer writes nan for a return it does not have yet: any number is fine
        if (!parse_double(value, x)) {
          bad(n, key, "a number", value);
        } else {
          (key == "steps_per_s" ? s.steps_per_s : s.last_eval_return) = x;
        }
      }
    }
    if (s.problem.empty() && trainer_state.empty()) {
      s.problem = path + (text->empty() ? ": empty file" : ":1: state: missing") +
                  " (expected state: running, finished, interrupted or failed)";
    }
  }
  if (!lock_is_ours && train::run_dir_locked(run_dir)) {
    s.state = "running";
  } else if (!s.problem.empty()) {
    s.state = "unreadable";
  } else if (trainer_state.empty()) {
    s.state = "pending";
  } else if (trainer_state == "finished") {
    s.state = s.step >= configured_total_steps ? "done" : "partial";
  } else if (trainer_state == "running") {
    s.state = "stopped";  // no process holds the lock: it was killed
  } else {
    s.state = trainer_state;  // interrupted, failed
  }
  return s;
}

std::string config_conflict(const std::string& run_dir, const config::RunConfig& cfg, const std::string& who) {
  const std::string path = run_dir + "/config.yaml";
  if (!fs::exists(path)) return "";
  config::RunConfig old;
  try {
    old = config::load_saved_run_config(path, {});
  } catch (const Error& e) {
    return path + ": cannot be read as a run config (" + std::string(e.what()) + ")";
  }
  if (config::config_hash(old) == config::config_hash(cfg)) return "";
  // the first differing setting (the keys config_hash leaves out may differ: a sweep with a larger
  // budget extends its runs)
  const std::string diff = config::first_difference(old, cfg, "run", who);
  if (!diff.empty()) return path + ": trained with a different config than the " + who + "'s (" + diff + ")";
  return path + ": trained with a different config than the " + who + "'s";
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

// true when configs/<run>.yaml no longer holds the settings this sweep planned for the run
bool superseded(const std::string& root, const Run& r) {
  try {
    return plan_id(config::load_run_config(config_path(root, r), {})) != plan_id(r.config);
  } catch (const Error&) {
    return false;  // unreadable: the run's own failure says why
  }
}

// how a child ended, from waitpid's status: "signal 15", "exit 1"
std::string exit_text(int wstatus) {
  return WIFSIGNALED(wstatus) ? "signal " + std::to_string(WTERMSIG(wstatus))
                              : "exit " + std::to_string(WEXITSTATUS(wstatus));
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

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
    const std::string sps = live && r.steps_per_s > 0 ? fixed(r.steps_per_s, 1) : "-";
    const std::string eval = r.last_eval_step >= 0 ? fixed(r.last_eval_return, 1) : "-";
    std::string eta = "-";
    if (live && r.steps_per_s > 0) {
      eta = format_duration(static_cast<double>(r.total_steps - r.step) / r.steps_per_s);
    }
    os << pad(s.runs[i].name, wname) << "  " << pad(states[i], wstate) << "  " << pad(step, 21, true) << "  "
       << pad(sps, 8, true) << "  " << pad(eval, 10, true) << "  " << pad(eta, 8, true) << "\n";
  }
  return os.str();
}

namespace {

// the last `n` lines of a file
std::string tail(const std::string& path, std::size_t n) {
  std::optional<std::string> text;
  try {
    text = read_file_if_exists(path, "", 64ull << 20);
  } catch (const Error& e) {
    return "  (" + std::string(e.what()) + ")\n";
  }
  if (!text) return "  (no " + path + ")\n";
  std::istringstream f(*text);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(f, line)) {
    lines.push_back(line);
    if (lines.size() > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += "  | " + l + "\n";
  return out;
}

struct Child {
  pid_t pid = -1;
};

pid_t spawn(const std::string& caerl, const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(caerl.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  CAERL_CHECK(fd >= 0, log, ": cannot open: ", std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw Error(std::string("fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // its own process group: a terminal's Ctrl-C reaches the sweep alone, which then stops
    // every run with one SIGTERM (a second signal would kill a run before its checkpoint)
    ::setpgid(0, 0);
    // the run dies with its sweep: a SIGTERM when the sweep ends in any way (kill -9 included),
    // so it writes its checkpoint and stops instead of training on as an orphan (which a
    // re-run would find busy). The parent may have died before this line: then at once
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::raise(SIGTERM);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execv(caerl.c_str(), argv.data());
    std::fprintf(stderr, "caerl sweep: cannot run %s: %s\n", caerl.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

}  // namespace

std::size_t next_to_start(const std::vector<std::size_t>& queue, const std::vector<std::int64_t>& cores_of,
                          std::size_t running, std::int64_t cores_used, const LocalOptions& o) {
  if (queue.empty() || (o.jobs > 0 && running >= static_cast<std::size_t>(o.jobs))) return queue.size();
  if (o.cores <= 0 || running == 0) return 0;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    if (cores_used + cores_of[queue[k]] <= o.cores) return k;
  }
  return queue.size();
}

int run_local(const Sweep& s, const LocalOptions& o) {
  const std::size_t n = s.runs.size();
  std::error_code ec;
  fs::create_directories(fs::path(o.root) / "logs", ec);
  CAERL_CHECK(!ec, o.root, ": cannot create: ", ec.message());

  std::vector<RunStatus> st(n);
  std::vector<std::string> label(n);  // the local runner's own state: queued, failed (exit 1), ...
  std::vector<Child> child(n);
  std::vector<std::size_t> queue;
  int skipped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
    if (st[i].state == "done") {
      label[i] = "done (before)";
      ++skipped;
    } else if (st[i].state == "running") {
      label[i] = "busy (other process)";
    } else {
      label[i] = st[i].step > 0 ? "queued (resumes)" : "queued";
      queue.push_back(i);
    }
  }
  std::string at_once = o.jobs > 0 ? std::to_string(o.jobs) + " at a time" : "";
  if (o.cores > 0)
    at_once += (at_once.empty() ? "" : ", ") + std::string("as many as ") + std::to_string(o.cores) + " cores hold";
  if (at_once.empty()) at_once = "all at once";
  std::printf("caerl sweep %s: %zu runs, %d done before, %zu to run, %s -> %s\n", s.file.c_str(), n, skipped,
              queue.size(), at_once.c_str(), o.root.c_str());

  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  auto clock_now = [] {
    const std::time_t now = std::time(nullptr);
    char when[16];
    std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&now));
    return std::string(when);
  };
  // on a terminal the table is redrawn in place; otherwise (a log file, a pipe) it is printed
  // every plain_refresh_s, and every state change is one line
  std::size_t drawn_lines = 0;
  auto draw = [&] {
    const std::string table = format_status_table(s, st, label);
    if (tty) {
      if (drawn_lines > 0) std::printf("\033[%zuA\033[J", drawn_lines);
      drawn_lines = static_cast<std::size_t>(std::count(table.begin(), table.end(), '\n'));
    } else {
      std::printf("-- %s\n", clock_now().c_str());
    }
    std::fputs(table.c_str(), stdout);
    std::fflush(stdout);
  };
  // messages between redraws go above the table
  auto say = [&](const std::string& msg) {
    if (tty && drawn_lines > 0) std::printf("\033[%zuA\033[J", drawn_lines);
    drawn_lines = 0;
    std::fputs(msg.c_str(), stdout);
    std::fflush(stdout);
  };
  std::vector<std::string> shown(n);
  auto shown_state = [&](std::size_t i) { return label[i].empty() ? st[i].state : label[i]; };
  for (std::size_t i = 0; i < n; ++i) shown[i] = shown_state(i);
  // true when some run's state changed; without a terminal each change is printed as a line
  auto note_changes = [&] {
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      const std::string now = shown_state(i);
      if (now == shown[i]) continue;
      shown[i] = now;
      any = true;
      if (!tty) {
        std::string line = clock_now() + " " + s.runs[i].name + ": " + now + " at step " + std::to_string(st[i].step) +
                           "/" + std::to_string(st[i].total_steps);
        if (st[i].last_eval_step >= 0) line += ", last eval " + fixed(st[i].last_eval_return, 1);
        std::printf("%s\n", line.c_str());
      }
    }
    std::fflush(stdout);
    return any;
  };

  std::size_t running = 0;
  std::int64_t cores_used = 0;
  std::vector<std::int64_t> cores_of(n);
  for (std::size_t i = 0; i < n; ++i) cores_of[i] = config::cores_per_run(s.runs[i].config);
  int failed = 0, interrupted = 0, seen_interrupts = 0;
  // runs another process is training (found busy): they take places of --jobs like our own, and
  // are looked at again each round (when one ends, its place is free)
  const auto busy_elsewhere = [&] {
    std::size_t b = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid > 0 || label[i] != "busy (other process)") continue;
      st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      if (st[i].state == "running") {
        ++b;
      } else {
        label[i] = st[i].state == "done" ? "done (other process)" : "left by another process (" + st[i].state + ")";
      }
    }
    return b;
  };
  auto last_table = Clock::now();
  draw();
  for (;;) {
    const int interrupts = o.interrupts ? o.interrupts->load() : 0;
    if (interrupts > seen_interrupts) {
      seen_interrupts = interrupts;
      const int sig = interrupts >= 2 ? SIGKILL : SIGTERM;
      for (std::size_t i = 0; i < n; ++i) {
        if (child[i].pid > 0) ::kill(child[i].pid, sig);
      }
      for (std::size_t i : queue) label[i] = "not started";
      queue.clear();
      say(interrupts >= 2 ? "caerl sweep: second interrupt: killing the runs (they resume from their last checkpoint)\n"
                          : "caerl sweep: stopping: every running run writes a checkpoint (Ctrl-C again to kill)\n");
    }
    const std::size_t others = busy_elsewhere();
    for (;;) {
      const std::size_t k = next_to_start(queue, cores_of, running + others, cores_used, o);
      if (k == queue.size()) break;
      const std::size_t i = queue[k];
      queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(k));
      const Run& r = s.runs[i];
      child[i].pid =
          spawn(o.caerl,
                {"train", config_path(o.root, r), "--out", run_dir(o.root, r), "--quiet", "--plan", plan_id(r.config)},
                log_path(o.root, r));
      label[i] = "";
      ++running;
      cores_used += cores_of[i];
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid <= 0) continue;
      int wstatus = 0;
      const pid_t w = ::waitpid(child[i].pid, &wstatus, WNOHANG);
      if (w == 0) continue;
      child[i].pid = -1;
      --running;
      cores_used -= cores_of[i];
      st[i] = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      const bool ok = WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0 && st[i].state == "done";
      if (ok) {
        label[i] = "done";
      } else if (st[i].state == "interrupted" || (seen_interrupts > 0 && st[i].state != "failed")) {
        label[i] = "interrupted";
        ++interrupted;
        if (st[i].state != "interrupted") {
          // stopped, but not by its own checkpoint-and-exit (a signal, a crash): it resumes from
          // its previous checkpoint; say how it ended, with its log
          const std::string how = exit_text(wstatus);
          label[i] = "interrupted (" + how + ", no checkpoint)";
          say("caerl sweep: run " + s.runs[i].name + " ended by " + how +
              " before writing its interrupt checkpoint; it resumes from its previous one. Last lines of " +
              log_path(o.root, s.runs[i]) + ":\n" + tail(log_path(o.root, s.runs[i]), 12));
        }
      } else if (st[i].state == "running") {
        // another process took the run directory between the look at its status and the start
        // (a second sweep, a hand-started resume): the run is theirs, not a failure
        label[i] = "busy (other process)";
      } else if (superseded(o.root, s.runs[i])) {
        // its config was re-planned by another invocation (caerl train --plan refused it): that
        // invocation runs it
        label[i] = "superseded (re-planned by another invocation)";
      } else {
        ++failed;
        const std::string why = exit_text(wstatus);
        label[i] = "FAILED (" + why + ")";
        say("caerl sweep: run " + s.runs[i].name + " failed (" + why + "); the other runs go on. Last lines of " +
            log_path(o.root, s.runs[i]) + ":\n" + tail(log_path(o.root, s.runs[i]), 12) +
            (fs::exists(run_dir(o.root, s.runs[i]) + "/log.txt")
                 ? "  full log: " + run_dir(o.root, s.runs[i]) + "/log.txt\n"
                 : std::string()));
      }
    }
    if (running == 0 && queue.empty()) break;
    for (std::size_t i = 0; i < n; ++i) {
      if (child[i].pid <= 0) continue;
      const RunStatus now = read_status(run_dir(o.root, s.runs[i]), s.runs[i].config.train.total_steps);
      st[i] = now;
      if (st[i].state == "pending")
        label[i] = "starting";
      else if (label[i] == "starting")
        label[i] = "";
    }
    const bool changed = note_changes();
    const double since_table = std::chrono::duration<double>(Clock::now() - last_table).count();
    if ((tty && (changed || since_table >= o.refresh_s)) || (!tty && since_table >= o.plain_refresh_s)) {
      draw();
      last_table = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(tty ? o.refresh_s : 0.5));
  }
  note_changes();
  draw();
  int done = 0;
  for (std::size_t i = 0; i < n; ++i) done += st[i].state == "done";
  std::printf("caerl sweep: %d/%zu runs done, %d failed, %d interrupted\n", done, n, failed, interrupted);
  if (seen_interrupts > 0 || interrupted > 0) {
    std::printf("caerl sweep: re-run the same command to resume the unfinished runs\n");
    return 130;
  }
  if (failed > 0) return 1;
  if (done < static_cast<int>(n)) {
    // nothing failed here, but not every run is done: others hold them, or left them unfinished
    std::printf(
        "caerl sweep: %zu run(s) not done (held or left unfinished by other processes, or re-planned); "
        "re-run the same command once they are free\n",
        n - static_cast<std::size_t>(done));
    return 3;
  }
  return 0;
}

namespace {

// "0-3,5,7-9"
std::string index_ranges(const std::vector<std::size_t>& idx) {
  std::string out;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && idx[j + 1] == idx[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(idx[i]);
    if (j > i) out += "-" + std::to_string(idx[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace

void check_slurm_options(const Sweep& s, const std::string& root_dir) {
  const SlurmOptions& so = s.slurm;
  const std::string root = fs::absolute(root_dir).string();
  std::string bad;
  const auto check = [&](const std::string& what, const std::string& problem) {
    if (!problem.empty()) bad += "\n  " + what + ": " + problem;
  };
  check("sweep.slurm.mem (--mem)", config::sbatch_word()(so.mem));
  check("sweep.slurm.time (--time)", config::sbatch_word()(so.time));
  check("sweep.slurm.partition (--partition)", config::sbatch_word(true)(so.partition));
  check("sweep.slurm.account (--account)", config::sbatch_word(true)(so.account));
  check("sweep.slurm.extra (--sbatch)", config::sbatch_line()(so.extra));
  check("the sweep directory (--out), written into #SBATCH --output",
        config::sbatch_word()(root).empty() && root.find('%') == std::string::npos
            ? ""
            : "a path with spaces, line breaks or '%' (sbatch expands it): '" + root + "'");
  CAERL_CHECK(bad.empty(), s.file, ": cannot write the Slurm job script; nothing was written:", bad);
}

namespace {

// what a command run through the shell printed (its stdout, and stderr where it redirects it)
struct ShellOutput {
  bool started = false;  // false: the shell could not be started (errno says why)
  int status = -1;       // pclose's status
  std::string text;
};
ShellOutput shell_output(const std::string& cmd) {
  ShellOutput r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  r.started = true;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) r.text += buf;
  r.status = ::pclose(p);
  return r;
}

// the name of the sweep's Slurm jobs (squeue shows it; queued_plans() matches it)
std::string slurm_job_name(const Sweep& s) { return "caerl-" + s.experiment; }

// the runs the tasks of earlier submissions (slurm/job_ids.txt; each job's <job>.runs maps task
// indices to "name plan") still hold in the queue (pending, running, ...), each with the plan ids
// its queued tasks were submitted with. `note` says why it could not tell (no squeue): those runs
// are then submitted again. Only jobs named `job_name` count: an id in job_ids.txt that Slurm has
// since given to another job of the user (a cluster reset restarts the ids) is not ours
std::map<std::string, std::set<std::string>> queued_plans(const fs::path& dir, const std::string& job_name,
                                                          std::string& note) {
  std::map<std::string, std::set<std::string>> out;
  std::set<std::string> jobs;
  {
    // the sweep root's own files, read as every file caerl reads: regular files only
    std::istringstream ids(read_file_if_exists((dir / "job_ids.txt").string(), "", 16ull << 20).value_or(""));
    for (std::string line; std::getline(ids, line);) {
      if (!trim(line).empty()) jobs.insert(trim(line));
    }
  }
  if (jobs.empty()) return out;
  const struct passwd* pw = ::getpwuid(::geteuid());
  const std::string user = pw != nullptr ? pw->pw_name : std::to_string(::geteuid());
  const std::string cmd = "squeue -h -r -o '%i %T %j' -u " + shell_quote(user) + " 2>&1";
  const ShellOutput q = shell_output(cmd);
  const std::string& text = q.text;
  if (q.status != 0) {
    note = "cannot ask squeue which tasks of the earlier submissions (" + (dir / "job_ids.txt").string() +
           ") are still queued (" + trim(text).substr(0, 200) +
           "): their runs are submitted again (a duplicate "
           "task exits when it finds its run taken or done)";
    return out;
  }
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> runs_of;  // job -> (name, plan) by index
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string id, state, listed_name;
    fields >> id >> state;
    std::getline(fields >> std::ws, listed_name);  // the job name, last: it may hold spaces
    if (listed_name != job_name) continue;
    // a task that will still start or is running (not one COMPLETING after it ended)
    static const std::set<std::string> kLive = {"PENDING",      "RUNNING",     "CONFIGURING", "REQUEUED",
                                                "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING",    "SUSPENDED"};
    if (!kLive.count(state)) continue;
    const auto us = id.find('_');
    if (us == std::string::npos || !jobs.count(id.substr(0, us))) continue;
    const std::string job = id.substr(0, us);
    char* end = nullptr;
    const long index = std::strtol(id.c_str() + us + 1, &end, 10);
    if (end == id.c_str() + us + 1 || index < 0) continue;  // "123_[0-4]": a range squeue did not expand
    auto [it, fresh] = runs_of.try_emplace(job);
    if (fresh) {
      std::istringstream f(read_file_if_exists((dir / (job + ".runs")).string(), "", 64ull << 20).value_or(""));
      for (std::string name, plan; f >> name >> plan;) it->second.emplace_back(name, plan);
    }
    if (static_cast<std::size_t>(index) >= it->second.size()) continue;
    const auto& [name, plan] = it->second[static_cast<std::size_t>(index)];
    out[name].insert(plan);
  }
  return out;
}

}  // namespace

int run_slurm(const Sweep& s, const SlurmRunOptions& o) {
  const fs::path root = fs::absolute(o.root);
  const fs::path dir = root / "slurm";
  std::error_code ec;
  fs::create_directories(dir, ec);
  CAERL_CHECK(!ec, dir.string(), ": cannot create: ", ec.message());

  // runs whose task of an earlier submission is still queued with the same plan are not
  // submitted twice (a task with another plan refuses to start: its run is submitted again)
  std::string queue_note;
  const std::map<std::string, std::set<std::string>> queued = queued_plans(dir, slurm_job_name(s), queue_note);
  std::vector<std::string> plans;  // plan_id of each run, in the order of s.runs
  for (const Run& r : s.runs) plans.push_back(plan_id(r.config));
  if (!queue_note.empty()) std::printf("caerl sweep: warning: %s\n", queue_note.c_str());
  std::vector<std::size_t> todo;
  int busy = 0, in_queue = 0;
  for (std::size_t i = 0; i < s.runs.size(); ++i) {
    const RunStatus st = read_status(run_dir(root.string(), s.runs[i]), s.runs[i].config.train.total_steps);
    if (st.state == "done") continue;
    if (st.state == "running") {
      ++busy;
      continue;
    }
    if (const auto q = queued.find(s.runs[i].name); q != queued.end() && q->second.count(plans[i])) {
      ++in_queue;
      continue;
    }
    todo.push_back(i);
  }
  std::printf(
      "caerl sweep %s (slurm): %zu runs, %zu to submit, %d running elsewhere, %d queued in Slurm already, "
      "%zu done\n",
      s.file.c_str(), s.runs.size(), todo.size(), busy, in_queue,
      s.runs.size() - todo.size() - static_cast<std::size_t>(busy) - static_cast<std::size_t>(in_queue));
  if (todo.empty()) return 0;

  const SlurmOptions& so = s.slurm;
  check_slurm_options(s, root.string());
  const std::string caerl = !so.caerl.empty() ? so.caerl : o.caerl;
  // one job array per distinct cpu count (sweep.slurm.cpus, or each run's train.threads x
  // train.critic_threads): a one-core run does not ask for the cores of a two-core one
  std::map<std::int64_t, std::vector<std::size_t>> by_cpus;
  for (std::size_t i : todo) by_cpus[so.cpus != 0 ? so.cpus : config::cores_per_run(s.runs[i].config)].push_back(i);
  // sweep.sbatch, or sweep_cpus<N>.sbatch when there are several
  const auto script_for = [&](std::int64_t cpus) {
    return dir / (by_cpus.size() == 1 ? std::string("sweep.sbatch") : "sweep_cpus" + std::to_string(cpus) + ".sbatch");
  };
  // the scripts of an earlier submission go: which files there are depends on the runs left
  std::vector<fs::path> old_scripts;
  for (const auto& f : fs::directory_iterator(dir, ec)) {
    if (f.path().filename().string().rfind("sweep", 0) == 0 && f.path().extension() == ".sbatch") {
      old_scripts.push_back(f.path());
    }
  }
  for (const auto& f : old_scripts) fs::remove(f, ec);
  for (const auto& [cpus, tasks] : by_cpus) {
    const fs::path script = script_for(cpus);
    std::ofstream f(script);
    f << "#!/bin/bash\n"
      << "# written by `caerl sweep " << s.file << " --backend slurm`: one array task per run;\n"
      << "# each runs `caerl train` on its resolved config (resumes from its checkpoint if any)\n"
      << "#SBATCH --job-name=" << slurm_job_name(s) << "\n"
      << "#SBATCH --array=" << index_ranges(tasks) << (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "")
      << "\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --cpus-per-task=" << cpus << "\n"
      << "#SBATCH --mem=" << so.mem << "\n"
      << "#SBATCH --time=" << so.time << "\n"
      << "#SBATCH --output=" << (dir / "%A_%a.out").string()
      << "\n"
      // SIGTERM two minutes before the time limit: the trainer checkpoints and exits
      << "#SBATCH --signal=B:TERM@120\n";
    if (!so.partition.empty()) f << "#SBATCH --partition=" << so.partition << "\n";
    if (!so.account.empty()) f << "#SBATCH --account=" << so.account << "\n";
    for (const auto& e : so.extra) f << "#SBATCH " << e << "\n";
    // each task's run and the plan it was submitted with (caerl train --plan refuses a config
    // that another sweep invocation rewrote while the task was pending)
    f << "set -euo pipefail\nruns=(\n";
    for (const Run& r : s.runs) f << "  " << shell_quote(r.name) << "\n";
    f << ")\nplans=(\n";
    for (const auto& plan : plans) f << "  " << plan << "\n";
    f << ")\nroot=" << shell_quote(root.string()) << "\n"
      << "name=${runs[$SLURM_ARRAY_TASK_ID]}\n"
      << "echo \"caerl sweep task $SLURM_ARRAY_TASK_ID: $name on $(hostname)\"\n"
      << "exec " << shell_quote(caerl) << " train \"$root/configs/$name.yaml\" --out \"$root/$name\" --quiet"
      << " --plan \"${plans[$SLURM_ARRAY_TASK_ID]}\"\n";
    CAERL_CHECK(f.good(), script.string(), ": write failed");
    f.close();
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  }
  if (!o.submit) {
    for (const auto& [cpus, tasks] : by_cpus) {
      std::printf(
          "caerl sweep: wrote %s (%zu array tasks, %lld cpus each); not submitted (--no-submit). Submit "
          "with: sbatch %s\n",
          script_for(cpus).c_str(), tasks.size(), static_cast<long long>(cpus), script_for(cpus).c_str());
    }
    return 0;
  }
  // the task index -> run (and plan) map, the same for every array of this call (indices are
  // into s.runs), written beside each job for the next invocation's queue look
  std::ostringstream runs_map;
  for (std::size_t i = 0; i < s.runs.size(); ++i) runs_map << s.runs[i].name << " " << plans[i] << "\n";
  bool submitted_before = false;  // an earlier array of this call
  for (const auto& [cpus, tasks] : by_cpus) {
    const fs::path script = script_for(cpus);
    const std::string cmd = "sbatch --parsable " + shell_quote(script.string()) + " 2>&1";
    const ShellOutput sb = shell_output(cmd);
    CAERL_CHECK(sb.started, "cannot run sbatch: ", std::strerror(errno));
    const int rc = sb.status;
    const std::string out = trim(sb.text);
    if (rc != 0) {
      const bool missing = WIFEXITED(rc) && WEXITSTATUS(rc) == 127;
      throw Error("sbatch failed" + std::string(missing ? " (is Slurm installed? sbatch is not on PATH)" : "") + ": " +
                  out + "\n  the script is " + script.string() + "; --no-submit writes it without submitting" +
                  (submitted_before
                       ? " (the arrays before it were submitted, " + dir.string() +
                             "/job_ids.txt: scancel them before re-running, or their runs are queued twice)"
                       : ""));
    }
    const std::string job = out.substr(0, out.find(';'));
    write_file_atomically((dir / (job + ".runs")).string(), runs_map.str());
    std::ofstream(dir / "job_ids.txt", std::ios::app) << job << "\n";
    std::printf("caerl sweep: submitted job array %s (%zu tasks, %lld cpus each): %s\n", job.c_str(), tasks.size(),
                static_cast<long long>(cpus), script.c_str());
    submitted_before = true;
  }
  std::printf("  progress: caerl sweep status %s --out %s\n", s.file.c_str(), o.root.c_str());
  return 0;
}

}  // namespace caerl::sweep
