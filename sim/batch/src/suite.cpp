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

#include "trail/batch/population.hpp"
#include "trail/batch/sweep.hpp"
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

// The digest `h` continued over `text`.
std::uint64_t DigestText(const std::string& text, std::uint64_t h) {
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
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
          {"weight", c.weight},
          {"population", c.population},
          {"world_seed", c.world_seed},
          {"pass_fraction", c.pass_fraction},
          {"run_file", c.run_file}};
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
  c.population = j.value("population", c.name);
  c.world_seed = j.value("world_seed", std::uint64_t{0});
  c.pass_fraction = j.value("pass_fraction", 1.0);
  c.run_file = j.value("run_file", c.file);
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
  if (!c.population.empty() && c.population != c.name) {
    j["population"] = c.population;
    j["world_seed"] = c.world_seed;
  }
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

// One test case per scenario: a scenario of one world is its run; one of
// many worlds is its population's verdict, the worlds in its output.
std::string Junit(const std::vector<SuiteCase>& all, const std::vector<PopulationSummary>& populations,
                  double wall_time_s) {
  std::vector<SuiteCase> cases;
  for (const PopulationSummary& p : populations) {
    std::vector<const SuiteCase*> worlds;
    for (const SuiteCase& c : all)
      if ((c.population.empty() ? c.name : c.population) == p.name) worlds.push_back(&c);
    if (worlds.size() == 1 && worlds.front()->name == p.name) {
      cases.push_back(*worlds.front());
      continue;
    }
    SuiteCase c;
    c.name = p.name;
    c.file = p.file;
    c.status = p.status == "passed" ? SuiteStatus::kPassed : p.status == "failed" ? SuiteStatus::kFailed : SuiteStatus::kError;
    c.message = VerdictLine(p);
    for (const SuiteCase* w : worlds) {
      c.wall_time_s += w->wall_time_s;
      c.log_tail += w->name + ": " + std::string(Name(w->status)) + (w->message.empty() ? "" : " (" + w->message + ")") + "\n";
      if (w->status != SuiteStatus::kPassed)
        c.message += "\n" + w->name + " " + std::string(Name(w->status)) + ": " + w->message;
    }
    cases.push_back(c);
  }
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

// "12.3 [8.1, 20.4]", an open interval "[8.1, >]", nothing for no value.
std::string WithInterval(const common::Interval& i, const char* format) {
  auto one = [format](double v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, format, v);
    return std::string(buf);
  };
  std::string out = std::isfinite(i.estimate) ? one(i.estimate) : std::isinf(i.estimate) ? "beyond" : "";
  if (std::isnan(i.lo) && std::isnan(i.hi)) return out;
  return out + " [" + (std::isfinite(i.lo) ? one(i.lo) : "?") + ", " + (std::isfinite(i.hi) ? one(i.hi) : "&gt;") + "]";
}

// Each world's first failure (bars; a hatched bar reached the end of its
// route without failing first).
std::string PerWorldSvg(const PopulationSummary& p) {
  const int width = 420, height = 160, left = 48, bottom = 30, top = 10;
  double longest = 1;
  for (const WorldRun& w : p.runs) longest = std::max(longest, w.has_report ? w.first_failure_m : 0.0);
  const double pw = width - left - 10, ph = height - top - bottom;
  const double bar = pw / static_cast<double>(std::max<size_t>(1, p.runs.size()));
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  o << "<text x=\"" << left - 4 << "\" y=\"" << top + 8 << "\" text-anchor=\"end\">" << longest << "</text>\n";
  o << "<text x=\"" << left - 4 << "\" y=\"" << top + ph << "\" text-anchor=\"end\">0</text>\n";
  for (size_t k = 0; k < p.runs.size(); ++k) {
    const WorldRun& w = p.runs[k];
    const double v = w.has_report ? w.first_failure_m : 0;
    const double h = ph * v / longest;
    const char* colour = !w.has_report ? "#c33" : w.failed ? "#e8a33d" : "#4a9a4a";
    o << "<rect x=\"" << left + static_cast<double>(k) * bar + 1 << "\" y=\"" << top + ph - h << "\" width=\"" << std::max(1.0, bar - 2)
      << "\" height=\"" << h << "\" fill=\"" << colour << "\"><title>" << Xml(w.name) << ": " << v << " m, "
      << (w.failed ? "failed" : "no failure") << "</title></rect>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 6
    << "\" text-anchor=\"middle\">first failure (m) per world, by seed (green: none)</text>\n</svg>\n";
  return o.str();
}

// The populations' figures (only scenarios run on more than one world).
std::string PopulationsHtml(const std::vector<PopulationSummary>& populations) {
  std::ostringstream h;
  bool any = false;
  for (const PopulationSummary& p : populations) any |= p.worlds > 1;
  if (!any) return "";
  h << "<h2>Populations</h2>\n<p>Each figure with its 95 % confidence interval (a bootstrap over worlds, "
    << kBootstrapResamples << " resamples; the unaided fraction's is Wilson's).</p>\n";
  h << "<table>\n<tr><th>scenario</th><th>status</th><th>worlds</th><th>first failure, median (m)</th>"
       "<th>quartiles (m)</th><th>interventions per km (pooled)</th><th>km between interventions</th>"
       "<th>driven to the end unaided</th><th>median overlap</th><th>|lateral| (m)</th><th>|heading| (deg)</th></tr>\n";
  for (const PopulationSummary& p : populations) {
    if (p.worlds <= 1) continue;
    h << "<tr class=\"" << p.status << "\"><td>" << Xml(p.name) << "</td><td>" << p.status << "</td><td>"
      << Xml(VerdictLine(p)) << "</td><td>" << WithInterval(p.first_failure_median_m, "%.1f") << "</td><td>"
      << WithInterval(p.first_failure_q1_m, "%.1f") << " &ndash; " << WithInterval(p.first_failure_q3_m, "%.1f")
      << "</td><td>" << WithInterval(p.interventions_per_km, "%.1f") << "</td><td>"
      << WithInterval(p.km_between_interventions, "%.3f") << "</td><td>" << WithInterval(p.unaided_fraction, "%.2f")
      << "</td><td>" << WithInterval(p.median_overlap, "%.3f") << "</td><td>"
      << WithInterval(p.median_abs_lateral_m, "%.3f") << "</td><td>" << WithInterval(p.median_abs_heading_error_deg, "%.2f")
      << "</td></tr>\n";
  }
  h << "</table>\n";
  for (const PopulationSummary& p : populations) {
    if (p.worlds <= 1) continue;
    h << "<h3>" << Xml(p.name) << "</h3>\n<div>"
      << SurvivalSvg({{p.name + " (" + std::to_string(p.worlds) + " worlds)", "#2a6ebb", p.survival, p.longest_m}})
      << PerWorldSvg(p) << "</div>\n";
  }
  return h.str();
}

std::string Html(const std::vector<SuiteCase>& cases, const std::vector<PopulationSummary>& populations,
                 double wall_time_s) {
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
  h << "<h1>trailbed suite</h1>\n<p>";
  if (populations.size() != cases.size()) {
    size_t verdicts[3] = {0, 0, 0};
    for (const PopulationSummary& p : populations) ++verdicts[p.status == "passed" ? 0 : p.status == "failed" ? 1 : 2];
    h << populations.size() << (populations.size() == 1 ? " scenario: " : " scenarios: ") << verdicts[0] << " passed, " << verdicts[1] << " failed, " << verdicts[2]
      << " errors. Their " << cases.size() << " runs: ";
  } else {
    h << cases.size() << " scenarios: ";
  }
  h << passed << " passed, " << failed << " failed, " << errors << " errors; " << Duration(wall_time_s)
    << " wall time.</p>\n";
  h << PopulationsHtml(populations);
  if (cases.size() > populations.size()) h << "<h2>Runs</h2>\n";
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

std::uint64_t BuildDigest(const std::string& trailbed) { return Digest({fs::canonical(trailbed).string()}); }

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
  const std::vector<PopulationSummary> populations = Populations(cases);
  nlohmann::json population_json = nlohmann::json::array();
  std::map<std::string, int> verdicts{{"passed", 0}, {"failed", 0}, {"error", 0}};
  for (const PopulationSummary& p : populations) {
    population_json.push_back(ToJson(p));
    ++verdicts[p.status];
  }
  const nlohmann::json summary = {{"cases", outcomes},
                                  {"populations", population_json},
                                  {"totals", {{"scenarios", populations.size()},
                                              {"runs", cases.size()},
                                              {"passed", totals["passed"]},
                                              {"failed", totals["failed"]},
                                              {"errors", totals["error"]},
                                              {"scenarios_passed", verdicts["passed"]},
                                              {"scenarios_failed", verdicts["failed"]},
                                              {"scenarios_errors", verdicts["error"]}}},
                                  {"wall_time_s", {{"suite", wall_time_s}, {"runs", timing}}}};
  common::WriteFileAtomically(out / "junit.xml", Junit(cases, populations, wall_time_s));
  common::WriteFileAtomically(out / "summary.html", Html(cases, populations, wall_time_s));
  common::WriteFileAtomically(out / "summary.json", common::JsonText(summary));
}

std::pair<std::string, std::string> ParseSetting(const std::string& text) {
  const size_t eq = text.find('=');
  const std::string key = eq == std::string::npos ? "" : text.substr(0, eq);
  if (key.empty() || eq + 1 >= text.size())
    throw common::InputError("--set '" + text + "' is invalid: write KEY=VALUE, e.g. --set tracker.particles=25");
  for (const char* own : {"name", "seed", "world.seed"})
    if (key == own)
      throw common::InputError("--set " + key + " is invalid: a suite sets each world's name and seeds itself "
                               "(use --worlds and population.first_seed)");
  if (key.rfind("population.", 0) == 0 || key == "population")
    throw common::InputError("--set " + key + " is invalid: the population is the suite's (use --worlds)");
  return {key, text.substr(eq + 1)};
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
  // The build is part of every result's inputs, and so are the settings.
  const std::uint64_t build = BuildDigest(options.trailbed);
  std::string settings;
  for (const auto& [key, value] : options.set) settings += "\n--set " + key + "=" + value;
  if (!options.set.empty()) {
    // Each file with the settings, written and read in a scratch folder:
    // a bad key or value stops the suite before anything runs.
    const common::ScratchFolder scratch("suite");
    for (const std::string& file : all)
      WriteOverrideScenario(file, scratch.path().string(), scenario::LoadScenario(file).name, std::nullopt, options.set, "",
                            file + " with --set", "a check of --set");
  }

  // Every scenario is read first (a bad file stops the suite before
  // anything runs) and unrolled into its worlds; this shard takes every
  // N-th world of the whole list.
  std::vector<SuiteCase> cases;
  std::map<std::string, std::string> names;
  size_t position = 0;
  for (const std::string& file : all) {
    const specs::Scenario s = scenario::LoadScenario(file);
    const int worlds = options.worlds > 0 ? options.worlds : s.population.worlds;
    // A population of one on the scenario's own seed, nothing set, is the
    // scenario itself.
    const bool itself = options.set.empty() && worlds == 1 && s.population.first_seed == s.seed;
    std::vector<std::string> read = s.files;
    for (const auto& prop : s.world.props) read.push_back(prop.mesh);
    const std::uint64_t digest = Digest(read, build);
    for (int k = 0; k < worlds; ++k, ++position) {
      const std::uint64_t seed = s.population.first_seed + static_cast<std::uint64_t>(k);
      SuiteCase c;
      c.name = itself ? s.name : s.name + ".w" + std::to_string(seed);
      if (!common::IsSafeName(c.name))
        throw common::InputError(file + ": the run of world " + std::to_string(seed) + " would be named '" + c.name +
                                 "', which is invalid: " + common::kSafeNameRule + " (shorten the scenario's name)");
      if (const auto other = names.find(c.name); other != names.end())
        throw std::invalid_argument(file + ": run name '" + c.name + "' is also the name of a run of " + other->second +
                                    " (each run's folder is named after it)");
      names[c.name] = file;
      if (!options.shard.Holds(position)) continue;
      c.file = file;
      c.population = s.name;
      c.world_seed = itself ? s.world.seed : seed;
      c.pass_fraction = s.population.pass_fraction;
      c.run_file = itself ? file : (out / "worlds" / (c.name + ".yaml")).string();
      c.input_digest = itself ? digest : DigestText(c.name + settings, digest);
      c.weight = std::max(1.0, s.world.trail.length_m);
      cases.push_back(c);
    }
  }

  common::ClaimOutput(out, options.command);
  // Each world's scenario: an include of its file with the world's seeds.
  for (const SuiteCase& c : cases)
    if (c.run_file != c.file) {
      const std::string seed = std::to_string(c.world_seed);
      std::vector<std::pair<std::string, std::string>> keys = options.set;
      keys.emplace_back("world.seed", seed);
      WriteOverrideScenario(c.file, (out / "worlds").string(), c.name, c.world_seed, keys, "", c.file,
                            "Written by `trailbed suite`: world " + seed + " of " + c.population +
                                (settings.empty() ? "." : ", with" + settings.substr(1) + "."));
    }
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
      running.push_back({i, Launch(options.trailbed, cases[i].run_file, out / cases[i].name), Clock::now()});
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
  std::sort(cases.begin(), cases.end(), [](const SuiteCase& a, const SuiteCase& b) {
    return a.file != b.file ? a.file < b.file : a.world_seed < b.world_seed;
  });
  WriteSuiteReports(cases, out_dir, wall);
  return cases;
}

}  // namespace trail::batch
