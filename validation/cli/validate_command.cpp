// hbm validate: every validation case (validation_case.hpp, validation_cases.cpp) run and
// evaluated, the report written to DIR/report.md with the cases' PNGs, the scores recorded
// (validation/report/ratings.json) and checked against a record, the README's ratings table
// (issue 9). Every run is its own process (hbm run), at most --jobs at once.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "process_pool.hpp"
#include "ratings_record.hpp"
#include "validation_case.hpp"

namespace hbm::cli {

namespace {

using validation::shown;

const char* kValidateHelp =
    "usage: hbm validate [--out DIR] [--json] [--case NAME]... [--jobs N] [--fmu FILE]\n"
    "                    [--record FILE] [--check FILE] [--readme FILE]\n"
    "                    [--channels-from CHANNELS.csv] [--until MS] [--list]\n"
    "       hbm validate --readme-check FILE --record FILE\n"
    "\n"
    "Runs the load cases of every validation case through the FMU, each run its own process\n"
    "(hbm run CASE --out DIR/run/<run>, its output in DIR/run/<run>/run.txt), at most N at\n"
    "once, and evaluates the cases against their reference data (the cases: below, or --list).\n"
    "A failed run or evaluation fails its case (reported with the run's last lines); the other\n"
    "cases still finish, and the exit status is 1.\n"
    "  --out DIR            the report: DIR/report.md and the cases' PNGs (default\n"
    "                       validation/report/ of the source tree)\n"
    "  --json               print the results as JSON (otherwise a summary; the progress goes\n"
    "                       to stderr then)\n"
    "  --case NAME          this case only (repeatable)\n"
    "  --jobs N             at most N runs at once (default: the number of cores)\n"
    "  --fmu FILE           the FMU to run (default: each case file's, build/HumanBody.fmu)\n"
    "  --record FILE        write the scores (every case's; those of cases not run this time\n"
    "                       kept from FILE) to FILE; the default with the default --out:\n"
    "                       validation/report/ratings.json (not with --channels-from)\n"
    "  --check FILE         compare the scores with the record FILE: a score lower by more\n"
    "                       than 0.02 than recorded, or a recorded score missing, fails (exit\n"
    "                       status 1); higher ones are listed (record them)\n"
    "  --readme FILE        replace the ratings table in FILE (between the lines\n"
    "                       '<!-- hbm validate: ratings begin -->' and '... end -->') with the\n"
    "                       one of the record this run writes\n"
    "  --readme-check FILE  (with --record, nothing run) exit status 1 when FILE's ratings\n"
    "                       table is not the one the record gives\n"
    "  --channels-from CSV  the NBDL case only, rating this channels.csv (as hbm run writes\n"
    "                       it) instead of running\n"
    "  --until MS           the NBDL case only: rate its channels from the start to MS ms\n"
    "                       only, the volunteers too (a what-if: needs --out, not with\n"
    "                       --record, --check or --readme)\n"
    "  --list               list the cases and stop\n"
    "\n"
    "The cases:\n";

// A run of the validation: one process, serving one or more cases.
struct Job {
  std::string id;                   // Run::id (the directory DIR/run/<id>)
  std::filesystem::path case_file;  // the load case
  std::string about;                // wall-time hint
  std::vector<std::string> cases;   // the cases that use it
  std::filesystem::path dir;        // DIR/run/<id>
  double wall = 0.0;                // s
  bool ok = false;                  // exit status 0 and channels.csv written
  std::string message;              // why it failed (the end of run.txt)
};

// Runs the jobs, at most `jobs` at once (process_pool.hpp); progress to `info`.
void run_all(std::vector<Job>& all, int jobs, const std::string& fmu_override, std::FILE* info) {
  const std::string exe = self_exe();
  std::vector<ProcessSpec> specs;
  for (Job& j : all) {
    std::filesystem::create_directories(j.dir);
    ProcessSpec s;
    s.args = {exe, "run", j.case_file.string(), "--out", j.dir.string()};
    if (!fmu_override.empty()) s.args.insert(s.args.end(), {"--fmu", fmu_override});
    s.log = j.dir / "run.txt";
    specs.push_back(s);
  }
  size_t running = 0, started = 0, done = 0;
  run_processes(
      specs, jobs,
      [&](size_t i) {
        const Job& j = all[i];
        ++running;
        ++started;
        std::fprintf(info, "start %-24s %s (%s); %zu running, %zu waiting\n", j.id.c_str(),
                     shown(j.case_file).c_str(), j.about.c_str(), running, all.size() - started);
        std::fflush(info);
      },
      [&](size_t i, const ProcessEnd& end) {
        Job& j = all[i];
        --running;
        ++done;
        j.wall = end.wall;
        j.ok = end.exited0 && std::filesystem::exists(j.dir / "channels.csv");
        if (!j.ok) {
          const std::string how = end.exited0 ? "no channels.csv written" : end.how;
          j.message = "hbm run " + shown(j.case_file) + " failed (" + how + "); the end of " +
                      shown(j.dir / "run.txt") + ":\n" + tail(j.dir / "run.txt", 6);
        }
        std::fprintf(info, "end   %-24s %s in %.1f s; %zu of %zu done\n", j.id.c_str(),
                     j.ok ? "ok" : "FAILED", j.wall, done, all.size());
        if (!j.ok) std::fprintf(info, "%s\n", j.message.c_str());
        std::fflush(info);
      });
}

}  // namespace

int validate_command(const std::vector<std::string>& args) {
  const auto wall_start = std::chrono::steady_clock::now();
  const std::filesystem::path validation_dir = HBM_VALIDATION_DIR;
  std::string out_dir, channels_from, fmu_override, record_file, check_file, readme_file,
      readme_check;
  std::vector<std::string> only;
  bool json = false, list = false;
  double until_ms = 0.0;   // ms, > 0: --until
  std::string until_text;  // --until's value as given
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&] { return option_value(args, i); };
    if (a == "--help" || a == "-h") {
      std::fputs(kValidateHelp, stdout);
      for (const auto& c : validation::all_cases(validation_dir))
        std::printf("  %-20s %s\n", c.name.c_str(), c.description.c_str());
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--list") {
      list = true;
    } else if (a == "--out") {
      out_dir = value();
    } else if (a == "--case") {
      only.push_back(value());
    } else if (a == "--channels-from") {
      channels_from = value();
    } else if (a == "--until") {
      until_text = value();
      until_ms = positive_number_option(a, until_text);
    } else if (a == "--fmu") {
      fmu_override = value();
    } else if (a == "--jobs") {
      jobs = whole_number_option(a, value());
    } else if (a == "--record") {
      record_file = value();
    } else if (a == "--check") {
      check_file = value();
    } else if (a == "--readme") {
      readme_file = value();
    } else if (a == "--readme-check") {
      readme_check = value();
    } else {
      throw UsageError("unknown option or argument '" + a +
                       "' (hbm validate --help lists the options)");
    }
  }
  std::vector<validation::Case> cases = validation::all_cases(validation_dir);
  if (list) {
    for (const auto& c : cases) std::printf("%-20s %s\n", c.name.c_str(), c.description.c_str());
    return 0;
  }

  // The README check: nothing run.
  if (!readme_check.empty()) {
    if (record_file.empty()) throw UsageError("--readme-check needs --record FILE");
    const std::string want =
        validation::readme_block(validation::read_record(record_file),
                                 validation::shown(record_file), validation::shown(readme_check));
    const std::string have = validation::read_readme_block(readme_check);
    if (have == want) {
      std::printf("%s: the ratings table is the one %s gives\n", readme_check.c_str(),
                  record_file.c_str());
      return 0;
    }
    std::istringstream w(want), h(have);
    std::string lw, lh;
    int line = 0;
    while (true) {
      const bool gw = static_cast<bool>(std::getline(w, lw)),
                 gh = static_cast<bool>(std::getline(h, lh));
      ++line;
      if (!gw && !gh) break;
      if (!gw || !gh || lw != lh) {
        std::fprintf(stderr,
                     "hbm validate: %s: the ratings table is not the one %s gives (hbm "
                     "validate --readme %s writes it); line %d of the block:\n  is:        "
                     "%s\n  should be: %s\n",
                     readme_check.c_str(), record_file.c_str(), readme_check.c_str(), line,
                     gh ? lh.c_str() : "(the end)", gw ? lw.c_str() : "(the end)");
        break;
      }
    }
    return 1;
  }

  const bool default_out = out_dir.empty();
  if (until_ms > 0.0) {
    if (default_out)
      throw UsageError("--until " + until_text +
                       ": a what-if report needs --out DIR (validation/report/ is the whole "
                       "record's)");
    if (!record_file.empty() || !check_file.empty() || !readme_file.empty())
      throw UsageError("--until " + until_text +
                       ": not with --record, --check or --readme (the record rates the whole "
                       "record)");
    if (!only.empty() && (only.size() != 1 || only[0] != "nbdl_15g_frontal"))
      throw UsageError("--until applies to the case nbdl_15g_frontal only");
    only = {"nbdl_15g_frontal"};
  }
  if (default_out) out_dir = (validation_dir / "report").string();
  if (record_file.empty() && default_out && channels_from.empty())
    record_file = (validation_dir / "report" / "ratings.json").string();
  if (!readme_file.empty() && record_file.empty())
    throw UsageError(
        "--readme needs the record this run writes (the default --out, or --record FILE)");
  if (!readme_file.empty()) (void)validation::read_readme_block(readme_file);  // markers there?
  if (!channels_from.empty()) {
    if (!only.empty() && (only.size() != 1 || only[0] != "nbdl_15g_frontal"))
      throw UsageError("--channels-from applies to the case nbdl_15g_frontal only");
    only = {"nbdl_15g_frontal"};
  }
  std::vector<std::string> known;
  for (const auto& c : cases) known.push_back(c.name);
  if (!only.empty()) {
    std::vector<validation::Case> chosen;
    for (const std::string& n : only) {
      bool found = false;
      for (const auto& c : cases)
        if (c.name == n) {
          chosen.push_back(c);
          found = true;
        }
      if (!found) {
        std::string names;
        for (const auto& c : cases) names += (names.empty() ? "" : ", ") + c.name;
        throw UsageError("--case " + n + ": no such case (the cases: " + names + ")");
      }
    }
    cases = chosen;
  }
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path out(out_dir);
  // Progress and summaries go to stderr with --json (stdout is the JSON).
  std::FILE* info = json ? stderr : stdout;

  // The runs: one job per distinct run (a run id used by two cases with the same load case
  // file is run once).
  std::vector<Job> jobs_list;
  std::map<std::string, std::map<std::string, std::filesystem::path>> channels;  // case, run
  for (const auto& c : cases)
    for (const auto& r : c.runs) {
      if (!channels_from.empty()) {
        channels[c.name][r.id] = channels_from;
        continue;
      }
      auto same = std::find_if(jobs_list.begin(), jobs_list.end(),
                               [&](const Job& j) { return j.id == r.id; });
      if (same != jobs_list.end()) {
        if (std::filesystem::weakly_canonical(same->case_file) !=
            std::filesystem::weakly_canonical(r.case_file))
          throw std::logic_error("run id '" + r.id + "' names " + same->case_file.string() +
                                 " and " + r.case_file.string() + " (case " + c.name + ")");
        same->cases.push_back(c.name);
        continue;
      }
      Job j;
      j.id = r.id;
      j.case_file = r.case_file;
      j.about = r.about;
      j.cases = {c.name};
      j.dir = out / "run" / r.id;
      jobs_list.push_back(j);
    }
  std::map<std::string, std::string> failed;  // case -> why
  if (!jobs_list.empty()) {
    std::fprintf(info, "%zu runs, at most %d at once\n", jobs_list.size(), jobs);
    run_all(jobs_list, jobs, fmu_override, info);
    for (const Job& j : jobs_list)
      for (const std::string& c : j.cases) {
        if (j.ok) {
          channels[c][j.id] = j.dir / "channels.csv";
        } else {
          failed[c] += (failed[c].empty() ? "" : "\n") + j.message;
        }
      }
  }

  // The evaluations and the report.
  std::ostringstream md;
  md << "# Validation report\n\nWritten by `hbm validate` (validation/cli/validate_command.cpp, "
        "the cases in validation/cli/cases/). Every figure here comes from running the model.\n";
  nlohmann::ordered_json jcases = nlohmann::ordered_json::array();
  std::string text;
  std::vector<validation::RecordedScore> scores;
  std::vector<std::string> run_cases;
  for (const auto& c : cases) {
    run_cases.push_back(c.name);
    validation::Section s;
    if (failed.count(c.name) == 0) {
      try {
        validation::Context ctx{validation_dir, out, channels[c.name], 1e-3 * until_ms};
        s = c.evaluate(ctx);
      } catch (const std::exception& e) {
        failed[c.name] = "evaluation: " + std::string(e.what());
      }
    }
    nlohmann::ordered_json j;
    j["case"] = c.name;
    if (failed.count(c.name) != 0) {
      const std::string& why = failed[c.name];
      std::fprintf(stderr, "hbm validate: case %s failed: %s\n", c.name.c_str(), why.c_str());
      md << "\n## " << c.name << ": FAILED\n\n```\n" << why << "\n```\n";
      j["failed"] = why;
      jcases.push_back(j);
      text += c.name + ": FAILED\n";
      continue;
    }
    md << "\n## " << s.title << "\n\n" << s.markdown;
    for (const auto& [k, v] : s.json.items()) j[k] = v;
    nlohmann::ordered_json sc = nlohmann::ordered_json::array();
    for (const auto& x : s.scores) {
      nlohmann::ordered_json e;
      e["channel"] = x.channel;
      e["what"] = x.what;
      e["value"] = x.value;
      if (x.goal >= 0.0) e["goal"] = x.goal;
      sc.push_back(e);
      scores.push_back({c.name, x});
    }
    j["scores"] = sc;
    jcases.push_back(j);
    text += s.text;
  }
  const std::filesystem::path report = out / "report.md";
  {
    std::ofstream f(report, std::ios::binary);
    f << md.str();
    f.close();
    if (!f) throw std::runtime_error("cannot write " + report.string());
  }
  if (json) {
    nlohmann::ordered_json j;
    j["report"] = report.string();
    j["cases"] = jcases;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::fputs(text.c_str(), stdout);
  }
  std::fprintf(info, "wrote %s\n", report.string().c_str());

  // The record: this run's scores, those of the cases not run kept from the file.
  bool ok = failed.empty();
  if (!record_file.empty()) {
    if (!failed.empty()) {
      std::fprintf(info, "not recorded (%zu case(s) failed): %s unchanged\n", failed.size(),
                   record_file.c_str());
    } else {
      std::vector<validation::RecordedScore> kept;
      if (std::filesystem::exists(record_file)) kept = validation::read_record(record_file);
      std::vector<validation::RecordedScore> all;
      for (const std::string& name : known) {
        const bool ran = std::find(run_cases.begin(), run_cases.end(), name) != run_cases.end();
        for (const auto& r : ran ? scores : kept)
          if (r.case_name == name) all.push_back(r);
      }
      validation::write_record(all, record_file);
      std::fprintf(info, "wrote %s (%zu scores)\n", record_file.c_str(), all.size());
      if (!readme_file.empty()) {
        validation::write_readme_block(
            readme_file, validation::readme_block(validation::read_record(record_file),
                                                  validation::shown(record_file),
                                                  validation::shown(readme_file)));
        std::fprintf(info, "wrote the ratings table in %s\n", readme_file.c_str());
      }
    }
  }
  if (!check_file.empty()) {
    const bool passed =
        validation::check_scores(scores, validation::read_record(check_file), run_cases, known,
                                 validation::shown(check_file), info);
    ok = ok && passed;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::fprintf(info, "hbm validate: %zu case(s), %zu failed, wall time %.1f s (--jobs %d)\n",
               cases.size(), failed.size(), wall, jobs);
  return ok ? 0 : 1;
}

}  // namespace hbm::cli
