#include "trail/batch/suite.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "trail/common/files.hpp"
#include "trail/common/json_text.hpp"
#include "trail/common/output.hpp"
#include "trail/common/progress.hpp"
#include "trail/common/validation.hpp"
#include "trail/report/markup.hpp"
#include "trail/scenario/load.hpp"
#include "trail/specs/metrics.hpp"

namespace trail::batch {
namespace fs = std::filesystem;
using common::Duration;
using common::ReadFile;
using Clock = std::chrono::steady_clock;

namespace {

// FNV-1a, 64 bits: a digest of a scenario's input files (not a security hash).
std::uint64_t Digest(const std::vector<std::string>& files, std::uint64_t h = 1469598103934665603ull) {
  for (const std::string& f : files)
    for (unsigned char c : f + '\0' + ReadFile(f) + '\0') h = (h ^ c) * 1099511628211ull;
  return h;
}

// The last `lines` lines of a log, without characters XML cannot carry
// (a terminal's carriage returns, escape sequences).
std::string Tail(const std::string& text, int lines) {
  size_t start = text.size();
  for (int n = 0; n <= lines && start > 0;) {
    --start;
    if (text[start] == '\n') ++n;
  }
  std::string out;
  for (size_t i = start == 0 ? 0 : start + 1; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n' || c == '\t' || c >= 0x20) out += static_cast<char>(c);
  }
  return out;
}

SuiteStatus StatusNamed(const std::string& name) {
  for (const SuiteStatus s : {SuiteStatus::kPassed, SuiteStatus::kFailed, SuiteStatus::kError})
    if (Name(s) == name) return s;
  throw std::runtime_error("a suite result's status '" + name + "' is not one of: passed, failed, error");
}

nlohmann::json ToJson(const SuiteCase& c) {
  return {{"name", c.name},
          {"file", c.file},
          {"status", std::string(Name(c.status))},
          {"message", c.message},
          {"report", c.report_json.empty() ? nlohmann::json() : nlohmann::json::parse(c.report_json)},
          {"log_tail", c.log_tail},
          {"input_digest", c.input_digest},
          {"wall_time_s", c.wall_time_s},
          {"weight", c.weight}};
}

SuiteCase FromJson(const nlohmann::json& j) {
  SuiteCase c;
  c.name = j.at("name").get<std::string>();
  c.file = j.at("file").get<std::string>();
  c.status = StatusNamed(j.at("status").get<std::string>());
  c.message = j.at("message").get<std::string>();
  if (!j.at("report").is_null()) c.report_json = j.at("report").dump();
  c.log_tail = j.at("log_tail").get<std::string>();
  c.input_digest = j.at("input_digest").get<std::uint64_t>();
  c.wall_time_s = j.at("wall_time_s").get<double>();
  c.weight = j.at("weight").get<double>();
  return c;
}

// A JSON file the bed wrote; anything else is bad input naming the file.
nlohmann::json Json(const fs::path& file) {
  try {
    return nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw common::InputError(file.string() + ": not valid JSON (" + e.what() + ")");
  }
}

SuiteCase ResultAt(const fs::path& file) {
  try {
    return FromJson(Json(file));
  } catch (const nlohmann::json::exception& e) {
    throw common::InputError(file.string() + ": not a suite's result (" + e.what() + ")");
  } catch (const common::InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw common::InputError(file.string() + ": " + e.what());
  }
}

// What a case's outcome is, for summary.json: only what the run determines
// (no wall time), so two suites of the same build compare equal.
nlohmann::json Outcome(const SuiteCase& c) {
  nlohmann::json j = {{"name", c.name}, {"file", c.file}, {"status", std::string(Name(c.status))}, {"message", c.message}};
  if (!c.report_json.empty()) {
    const nlohmann::json r = nlohmann::json::parse(c.report_json);
    // Every metric of the registry the run has, and why it ended.
    std::vector<std::string> keys{"failure_reason", "world_hash", "expectations"};
    for (const specs::MetricInfo& m : specs::Metrics()) keys.emplace_back(m.name);
    for (const std::string& key : keys)
      if (r.contains(key)) j[key] = r[key];
  }
  return j;
}

std::string Xml(const std::string& text) { return report::markup::Escape(text); }

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", s);
  return buf;
}

std::string Junit(const std::vector<SuiteCase>& cases, double wall_time_s) {
  size_t failures = 0, errors = 0;
  for (const SuiteCase& c : cases) {
    failures += c.status == SuiteStatus::kFailed;
    errors += c.status == SuiteStatus::kError;
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"trailbed\" tests=\"" << cases.size() << "\" failures=\"" << failures << "\" errors=\""
    << errors << "\" time=\"" << Seconds(wall_time_s) << "\">\n";
  x << "  <testsuite name=\"trailbed.suite\" tests=\"" << cases.size() << "\" failures=\"" << failures
    << "\" errors=\"" << errors << "\" skipped=\"0\" time=\"" << Seconds(wall_time_s) << "\">\n";
  for (const SuiteCase& c : cases) {
    const std::string folder = fs::path(c.file).parent_path().filename().string();
    x << "    <testcase name=\"" << Xml(c.name) << "\" classname=\"trailbed." << Xml(folder.empty() ? "scenarios" : folder)
      << "\" time=\"" << Seconds(c.wall_time_s) << "\">\n";
    const std::string first = c.message.substr(0, c.message.find('\n'));
    if (c.status == SuiteStatus::kFailed)
      x << "      <failure message=\"" << Xml(first) << "\" type=\"expectation\">" << Xml(c.message) << "</failure>\n";
    else if (c.status == SuiteStatus::kError)
      x << "      <error message=\"" << Xml(first) << "\" type=\"run\">" << Xml(c.message) << "</error>\n";
    x << "      <system-out>" << Xml(c.log_tail) << "</system-out>\n";
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

std::string Html(const std::vector<SuiteCase>& cases, double wall_time_s) {
  size_t passed = 0, failed = 0, errors = 0;
  for (const SuiteCase& c : cases) {
    passed += c.status == SuiteStatus::kPassed;
    failed += c.status == SuiteStatus::kFailed;
    errors += c.status == SuiteStatus::kError;
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>trailbed suite</title>\n"
       "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
       "td,th{border:1px solid #bbb;padding:4px 8px;text-align:left;vertical-align:top}"
       ".passed{background:#d9f2d9}.failed{background:#ffe0b3}.error{background:#f8c8c8}"
       "pre{margin:0;white-space:pre-wrap}</style>\n</head>\n<body>\n";
  h << "<h1>trailbed suite</h1>\n<p>" << cases.size() << " scenarios: " << passed << " passed, " << failed
    << " failed, " << errors << " errors; " << Duration(wall_time_s) << " wall time.</p>\n";
  h << "<table>\n<tr><th>scenario</th><th>status</th><th>to the first failure (m)</th><th>with restarts (m)</th>"
       "<th>interventions per km</th><th>ended by</th><th>median overlap</th><th>expectations</th><th>wall time</th>"
       "<th>files</th></tr>\n";
  for (const SuiteCase& c : cases) {
    const nlohmann::json o = Outcome(c);
    char distance[32] = "", total[32] = "", per_km[32] = "", overlap[32] = "";
    if (o.contains("autonomous_distance_m"))
      std::snprintf(distance, sizeof distance, "%.1f", o["autonomous_distance_m"].get<double>());
    if (o.contains("total_autonomous_distance_m"))
      std::snprintf(total, sizeof total, "%.1f", o["total_autonomous_distance_m"].get<double>());
    if (o.contains("interventions_per_km"))
      std::snprintf(per_km, sizeof per_km, "%.1f", o["interventions_per_km"].get<double>());
    if (o.contains("median_overlap")) std::snprintf(overlap, sizeof overlap, "%.3f", o["median_overlap"].get<double>());
    std::string expectations;
    if (o.contains("expectations"))
      for (const auto& e : o["expectations"])
        expectations += std::string(e["passed"].get<bool>() ? "&#10003; " : "&#10007; ") +
                        Xml(e["message"].get<std::string>()) + "<br>";
    if (c.status == SuiteStatus::kError) expectations = "<pre>" + Xml(c.message) + "</pre>";
    const std::string name = Xml(c.name);
    const std::string status(Name(c.status));
    h << "<tr class=\"" << status << "\"><td>" << name << "</td><td>" << status << "</td><td>" << distance
      << "</td><td>" << total << "</td><td>" << per_km << "</td><td>" << Xml(o.value("failure_reason", "")) << "</td><td>" << overlap << "</td><td>" << expectations
      << "</td><td>" << Duration(c.wall_time_s) << "</td><td><a href=\"" << name << "/report.json\">report</a> "
      << "<a href=\"" << name << "/trace.csv\">trace</a> <a href=\"" << name << "/log.txt\">log</a></td></tr>\n";
  }
  h << "</table>\n</body>\n</html>\n";
  return h.str();
}

// One run in flight.
struct Running {
  size_t index;
  pid_t pid;
  Clock::time_point start;
  bool timed_out{false};
};

// Where a run's output goes while it runs (a file of the suite's own beside
// the run's folder); moved into the folder when the run is over.
fs::path LogWhileRunning(const fs::path& dir) { return dir.parent_path() / ("." + dir.filename().string() + ".log"); }

// Starts `trailbed run FILE --out DIR` in its own process group, its output
// into LogWhileRunning(DIR). The run replaces DIR as a whole when it
// finishes (common::OutputFolder), so a result from before stays until then.
pid_t Launch(const std::string& trailbed, const std::string& file, const fs::path& dir) {
  const std::string log = LogWhileRunning(dir).string();
  const std::string out = dir.string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot start a run: fork: ") + std::strerror(errno));
  if (pid == 0) {
    // The run dies with the suite (kill -9 included), so that a resumed
    // suite never meets a run of the killed one still writing.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    const char* argv[] = {trailbed.c_str(), "run", file.c_str(), "--out", out.c_str(), nullptr};
    execv(trailbed.c_str(), const_cast<char* const*>(argv));
    std::fprintf(stderr, "suite: cannot start %s: %s\n", trailbed.c_str(), std::strerror(errno));
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so that a kill right after fork reaches the group
  return pid;
}

// The case's outcome from how its process ended and what it left; its
// folder then holds the run's output (or, for an error, nothing of it),
// log.txt and result.json.
void Finish(SuiteCase& c, const fs::path& dir, int wait_status, bool timed_out, double timeout_s) {
  const fs::path log = LogWhileRunning(dir);
  const std::string log_text = fs::is_regular_file(log) ? ReadFile(log) : std::string();
  c.log_tail = Tail(log_text, 40);
  const fs::path report = dir / "report.json";
  const bool exited = WIFEXITED(wait_status);
  const int code = exited ? WEXITSTATUS(wait_status) : -1;
  // A run that exits 0 or 3 has just replaced its folder with a complete one.
  const bool complete = exited && (code == 0 || code == 3) && common::OutputCommand(dir) == "run" &&
                        fs::is_regular_file(report);
  if (timed_out) {
    c.status = SuiteStatus::kError;
    c.message = "time limit: killed after " + Duration(timeout_s) + " of wall time";
  } else if (!exited) {
    const int sig = WTERMSIG(wait_status);
    c.status = SuiteStatus::kError;
    c.message = std::string("crashed: killed by signal ") + std::to_string(sig) + " (" + strsignal(sig) + ")";
  } else if (complete) {
    c.report_json = ReadFile(report);
    const nlohmann::json r = nlohmann::json::parse(c.report_json);
    c.status = r.value("passed", true) ? SuiteStatus::kPassed : SuiteStatus::kFailed;
    c.message.clear();
    for (const auto& e : r.value("expectations", nlohmann::json::array()))
      if (!e["passed"].get<bool>()) c.message += (c.message.empty() ? "" : "\n") + e["message"].get<std::string>();
  } else {
    c.status = SuiteStatus::kError;
    // The run's own last words are the best message (e.g. a bad scenario).
    std::string last = c.log_tail;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    last = last.substr(last.find_last_of('\n') == std::string::npos ? 0 : last.find_last_of('\n') + 1);
    c.message = "exit code " + std::to_string(code) + (last.empty() ? "" : ": " + last);
  }
  if (c.status != SuiteStatus::kError) {
    common::WriteFileAtomically(dir / "log.txt", log_text);
  } else {
    // An error leaves no report behind that could be taken for a result:
    // the folder (an earlier result, if any) is replaced by the error's.
    common::OutputFolder folder(dir, "run");
    common::WriteFileAtomically(folder.path() / "log.txt", log_text);
    folder.Commit();
  }
  common::WriteFileAtomically(dir / "result.json", common::JsonText(ToJson(c)));
  std::error_code ignored;
  fs::remove(log, ignored);
}

// Runs still going when the suite is interrupted: asked to stop (each
// removes its unfinished output), waited for, their logs removed.
void StopAll(const std::vector<Running>& running, const fs::path& out, const std::vector<SuiteCase>& cases) {
  for (const Running& r : running) kill(-r.pid, SIGTERM);
  for (const Running& r : running) {
    int status = 0;
    waitpid(r.pid, &status, 0);
    std::error_code ignored;
    fs::remove(LogWhileRunning(out / cases[r.index].name), ignored);
  }
}

}  // namespace

std::string_view Name(SuiteStatus status) {
  switch (status) {
    case SuiteStatus::kPassed: return "passed";
    case SuiteStatus::kFailed: return "failed";
    case SuiteStatus::kError: return "error";
  }
  return "?";
}

Shard Shard::Parse(const std::string& text) {
  const size_t slash = text.find('/');
  int k = 0, n = 0;
  char extra = 0;
  if (slash == std::string::npos || std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &extra) != 2 || n < 1 || k < 1 ||
      k > n)
    throw std::invalid_argument("--shard = '" + text + "' is invalid: must be K/N with 1 <= K <= N (e.g. 2/4)");
  return Shard{k - 1, n};
}

std::vector<std::string> SuiteFiles(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& input : inputs) {
    if (fs::is_directory(input)) {
      for (const auto& entry : fs::directory_iterator(input))
        if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path().string());
    } else if (fs::is_regular_file(input)) {
      files.push_back(input);
    } else {
      throw std::invalid_argument(input + ": no such scenario file or folder");
    }
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  if (files.empty()) throw std::invalid_argument("no scenario files (*.yaml) in: " + [&] {
    std::string all;
    for (const auto& i : inputs) all += (all.empty() ? "" : ", ") + i;
    return all;
  }());
  return files;
}

std::string ProgressLine(const SuiteProgress& p, int bar_width) {
  const double fraction = p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
  std::string line = bar_width > 0 ? common::Bar(fraction, bar_width) + " " : std::string();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%zu/%zu  %zu passed, %zu failed, %zu errors, %zu running  elapsed %s  ETA %s", p.done,
                p.total, p.passed, p.failed, p.errors, p.running, Duration(p.elapsed_s).c_str(),
                Duration(p.eta_s).c_str());
  return line + buf;
}

void WriteSuiteReports(const std::vector<SuiteCase>& cases, const std::string& out_dir, double wall_time_s) {
  const fs::path out(out_dir);
  nlohmann::json outcomes = nlohmann::json::array();
  nlohmann::json timing = nlohmann::json::object();
  std::map<std::string, int> totals{{"passed", 0}, {"failed", 0}, {"error", 0}};
  for (const SuiteCase& c : cases) {
    outcomes.push_back(Outcome(c));
    timing[c.name] = c.wall_time_s;
    ++totals[std::string(Name(c.status))];
  }
  const nlohmann::json summary = {{"cases", outcomes},
                                  {"totals", {{"scenarios", cases.size()},
                                              {"passed", totals["passed"]},
                                              {"failed", totals["failed"]},
                                              {"errors", totals["error"]}}},
                                  {"wall_time_s", {{"suite", wall_time_s}, {"runs", timing}}}};
  common::WriteFileAtomically(out / "junit.xml", Junit(cases, wall_time_s));
  common::WriteFileAtomically(out / "summary.html", Html(cases, wall_time_s));
  common::WriteFileAtomically(out / "summary.json", common::JsonText(summary));
}

std::vector<SuiteCase> RunSuite(const SuiteOptions& options, const std::function<void(const SuiteProgress&)>& progress) {
  if (options.jobs < 1) throw std::invalid_argument("-j = " + std::to_string(options.jobs) + " is invalid: must be >= 1");
  if (!(options.timeout_s > 0))
    throw std::invalid_argument("--timeout = " + std::to_string(options.timeout_s) + " is invalid: must be > 0");
  if (options.trailbed.empty() || !fs::is_regular_file(options.trailbed))
    throw std::invalid_argument("trailbed executable '" + options.trailbed + "' not found");
  const auto start = Clock::now();
  const std::vector<std::string> all = SuiteFiles(options.inputs);
  const fs::path out(options.out_dir);
  common::RequireReplaceable(out, options.command);
  // The build is part of every result's inputs.
  const std::uint64_t build = Digest({fs::canonical(options.trailbed).string()});

  // Every scenario of this shard is read first: a bad file stops the suite
  // before anything runs.
  std::vector<SuiteCase> cases;
  std::map<std::string, std::string> names;
  for (size_t i = 0; i < all.size(); ++i) {
    if (!options.shard.Holds(i)) continue;
    const specs::Scenario s = scenario::LoadScenario(all[i]);
    if (const auto other = names.find(s.name); other != names.end())
      throw std::invalid_argument(all[i] + ": scenario name '" + s.name + "' is also the name of " + other->second +
                                  " (each run's folder is named after its scenario)");
    names[s.name] = all[i];
    SuiteCase c;
    c.name = s.name;
    c.file = all[i];
    std::vector<std::string> read = s.files;
    for (const auto& prop : s.world.props) read.push_back(prop.mesh);
    c.input_digest = Digest(read, build);
    c.weight = std::max(1.0, s.world.trail.length_m);
    cases.push_back(c);
  }

  common::ClaimOutput(out, options.command);
  // What an earlier suite finished (and its inputs have not changed since)
  // is kept, when its folder is complete: the run's report for a pass or a
  // failure, the suite's own record for an error.
  std::vector<size_t> queue;
  SuiteProgress p;
  p.total = cases.size();
  double done_weight = 0, done_wall = 0;
  auto count = [&](const SuiteCase& c) {
    ++p.done;
    p.passed += c.status == SuiteStatus::kPassed;
    p.failed += c.status == SuiteStatus::kFailed;
    p.errors += c.status == SuiteStatus::kError;
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const fs::path result = out / cases[i].name / "result.json";
    if (!options.rerun && fs::is_regular_file(result)) {
      try {
        const SuiteCase earlier = FromJson(nlohmann::json::parse(ReadFile(result)));
        const fs::path dir = out / cases[i].name;
        const bool complete = common::OutputCommand(dir) == "run" &&
                              (earlier.status == SuiteStatus::kError ||
                               (fs::is_regular_file(dir / "report.json") &&
                                nlohmann::json::parse(ReadFile(dir / "report.json")).is_object()));
        if (complete && earlier.input_digest == cases[i].input_digest && earlier.file == cases[i].file) {
          cases[i] = earlier;
          count(earlier);
          continue;
        }
      } catch (const std::exception&) {
        // An unreadable result is run again.
      }
    }
    queue.push_back(i);
  }

  std::vector<Running> running;
  size_t next = 0;
  // The ETA: wall time per metre of trail so far, over what is left (runs
  // in flight count half done), shared by the jobs.
  auto report = [&] {
    if (!progress) return;
    p.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
    double left = 0;
    for (size_t n = next; n < queue.size(); ++n) left += cases[queue[n]].weight;
    for (const Running& r : running) left += 0.5 * cases[r.index].weight;
    p.eta_s = done_weight > 0 ? done_wall / done_weight * left / static_cast<double>(options.jobs) : -1;
    progress(p);
  };

  auto last_report = Clock::now() - std::chrono::seconds(10);
  while (next < queue.size() || !running.empty()) {
    if (const int signal = common::InterruptSignal()) {
      StopAll(running, out, cases);
      throw common::Interrupted(signal);
    }
    while (next < queue.size() && static_cast<int>(running.size()) < options.jobs) {
      const size_t i = queue[next++];
      running.push_back({i, Launch(options.trailbed, cases[i].file, out / cases[i].name), Clock::now()});
    }
    p.running = running.size();
    bool finished = false;
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t r = waitpid(it->pid, &status, WNOHANG);
      const double elapsed = std::chrono::duration<double>(Clock::now() - it->start).count();
      if (r == 0) {
        if (elapsed > options.timeout_s && !it->timed_out) {
          kill(-it->pid, SIGKILL);
          it->timed_out = true;
        }
        ++it;
        continue;
      }
      SuiteCase& c = cases[it->index];
      c.wall_time_s = elapsed;
      Finish(c, out / c.name, status, it->timed_out, options.timeout_s);
      count(c);
      done_weight += c.weight;
      done_wall += elapsed;
      finished = true;
      it = running.erase(it);
      p.running = running.size();
      p.finished = c.name + " " + std::string(Name(c.status)) + (c.message.empty() ? "" : ": " + c.message.substr(0, c.message.find('\n')));
      report();
      p.finished.clear();
      last_report = Clock::now();
    }
    p.running = running.size();
    if (!finished && Clock::now() - last_report >= std::chrono::seconds(1)) {
      report();
      last_report = Clock::now();
    }
    if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  report();
  WriteSuiteReports(cases, options.out_dir, std::chrono::duration<double>(Clock::now() - start).count());
  return cases;
}

std::vector<SuiteCase> MergeSuites(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  common::ClaimOutput(out_dir, "suite");
  std::vector<SuiteCase> cases;
  std::set<std::string> seen;
  double wall = 0;
  for (const std::string& dir : shard_dirs) {
    const fs::path summary = fs::path(dir) / "summary.json";
    if (!fs::is_regular_file(summary))
      throw std::invalid_argument(dir + ": no summary.json (not a suite's output folder, or the suite did not finish)");
    const nlohmann::json j = Json(summary);
    if (!j.is_object() || !j.contains("cases") || !j["cases"].is_array() || !j.contains("wall_time_s"))
      throw common::InputError(summary.string() + ": not a suite's summary (no cases or wall_time_s)");
    wall = std::max(wall, j["wall_time_s"]["suite"].get<double>());
    for (const auto& o : j["cases"]) {
      const std::string name = o["name"].get<std::string>();
      if (!seen.insert(name).second)
        throw std::invalid_argument(dir + ": scenario '" + name + "' is in two of the merged folders");
      if (!common::IsSafeName(name))
        throw common::InputError(summary.string() + ": scenario name '" + name + "' is invalid: " + common::kSafeNameRule);
      const fs::path result = fs::path(dir) / name / "result.json";
      if (!fs::is_regular_file(result)) throw common::InputError(result.string() + ": missing");
      cases.push_back(ResultAt(result));
      // The run's folder goes along, so that the merged summary's links work.
      const fs::path into = fs::path(out_dir) / name;
      if (fs::weakly_canonical(fs::path(dir) / name) != fs::weakly_canonical(into)) {
        common::OutputFolder folder(into, "run");
        fs::copy(fs::path(dir) / name, folder.path(),
                 fs::copy_options::recursive | fs::copy_options::overwrite_existing);
        folder.Commit();
      }
    }
  }
  std::sort(cases.begin(), cases.end(), [](const SuiteCase& a, const SuiteCase& b) { return a.file < b.file; });
  WriteSuiteReports(cases, out_dir, wall);
  return cases;
}

}  // namespace trail::batch
