// The record of hbm validate's scores, its check and the README table (ratings_record.hpp).
#include "ratings_record.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace hbm::cli::validation {

namespace {

double rounded(double v) {
  return std::round(v * 1e4) / 1e4;
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream f(file, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + file.string());
}

// Markdown table cells must not contain '|'.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

// Where the block lies in `text`: [begin, end) between the marker lines.
std::pair<size_t, size_t> block_range(const std::string& text, const std::filesystem::path& file) {
  const std::string b = std::string(kReadmeBegin) + "\n", e = std::string(kReadmeEnd);
  const size_t at_b = text.find(b);
  if (at_b == std::string::npos)
    throw std::runtime_error(file.string() + ": no line '" + kReadmeBegin + "'");
  const size_t begin = at_b + b.size();
  const size_t at_e = text.find(e, begin);
  if (at_e == std::string::npos)
    throw std::runtime_error(file.string() + ": no line '" + kReadmeEnd + "' after '" +
                             kReadmeBegin + "'");
  if (at_e > 0 && text[at_e - 1] != '\n')
    throw std::runtime_error(file.string() + ": '" + kReadmeEnd + "' must start a line");
  return {begin, at_e};
}

}  // namespace

std::vector<RecordedScore> read_record(const std::filesystem::path& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("scores") || !j["scores"].is_array())
    throw std::runtime_error(file.string() + ": no array 'scores'");
  std::vector<RecordedScore> out;
  for (size_t i = 0; i < j["scores"].size(); ++i) {
    const nlohmann::json& e = j["scores"][i];
    const std::string where = file.string() + ": scores[" + std::to_string(i) + "]";
    auto text = [&](const char* key) {
      if (!e.contains(key) || !e[key].is_string())
        throw std::runtime_error(where + "." + key + ": missing or not a string");
      return e[key].get<std::string>();
    };
    RecordedScore r;
    r.case_name = text("case");
    r.score.channel = text("channel");
    r.score.what = text("what");
    if (!e.contains("value") || !e["value"].is_number())
      throw std::runtime_error(where + ".value: missing or not a number");
    r.score.value = e["value"].get<double>();
    if (e.contains("goal") && e["goal"].is_number()) {
      r.score.goal = e["goal"].get<double>();
    } else if (e.contains("goal") && !e["goal"].is_null()) {
      throw std::runtime_error(where + ".goal: not a number or null");
    }
    out.push_back(r);
  }
  return out;
}

void write_record(const std::vector<RecordedScore>& scores, const std::filesystem::path& file) {
  nlohmann::ordered_json j;
  j["about"] =
      "hbm validate's scores (validation/cli/validation_case.hpp): figures of agreement with "
      "reference data, higher is better, in [0, 1]; written by hbm validate, checked by hbm "
      "validate --check (a score lower by more than the tolerance, or missing, fails)";
  j["tolerance"] = kTolerance;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const RecordedScore& r : scores) {
    nlohmann::ordered_json e;
    e["case"] = r.case_name;
    e["channel"] = r.score.channel;
    e["what"] = r.score.what;
    e["value"] = rounded(r.score.value);
    if (r.score.goal >= 0.0) {
      e["goal"] = rounded(r.score.goal);
    } else {
      e["goal"] = nullptr;
    }
    list.push_back(e);
  }
  j["scores"] = list;
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  write_text(file, j.dump(2) + "\n");
}

bool check_scores(const std::vector<RecordedScore>& now, const std::vector<RecordedScore>& record,
                  const std::vector<std::string>& run_cases,
                  const std::vector<std::string>& known_cases, const std::string& record_name,
                  std::FILE* out) {
  auto has = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  std::map<std::pair<std::string, std::string>, const RecordedScore*> recorded, current;
  for (const RecordedScore& r : record) recorded[{r.case_name, r.score.channel}] = &r;
  for (const RecordedScore& r : now) current[{r.case_name, r.score.channel}] = &r;
  int lower = 0, missing = 0, bad = 0, higher = 0, fresh = 0, compared = 0, skipped = 0;
  std::fprintf(out, "check against %s (tolerance %.2f):\n", record_name.c_str(), kTolerance);
  for (const RecordedScore& r : record) {
    const std::string name = r.case_name + " " + r.score.channel;
    if (!has(known_cases, r.case_name)) {
      std::fprintf(out, "  MISSING %s: recorded %.4f, but hbm validate has no case %s\n",
                   name.c_str(), r.score.value, r.case_name.c_str());
      ++missing;
      continue;
    }
    if (!has(run_cases, r.case_name)) {
      ++skipped;
      continue;
    }
    const auto it = current.find({r.case_name, r.score.channel});
    if (it == current.end()) {
      std::fprintf(out, "  MISSING %s: recorded %.4f, not given by this run\n", name.c_str(),
                   r.score.value);
      ++missing;
      continue;
    }
    ++compared;
    const double v = it->second->score.value;
    if (!std::isfinite(v)) {
      std::fprintf(out, "  NOT A NUMBER %s: recorded %.4f, now %g\n", name.c_str(), r.score.value,
                   v);
      ++bad;
    } else if (r.score.value - v > kTolerance) {
      std::fprintf(out, "  LOWER %s: recorded %.4f, now %.4f (%+.4f, more than %.2f lower)\n",
                   name.c_str(), r.score.value, v, v - r.score.value, kTolerance);
      ++lower;
    } else if (v - r.score.value >= 0.0005) {
      std::fprintf(out, "  higher than recorded: %s: recorded %.4f, now %.4f (%+.4f): record it\n",
                   name.c_str(), r.score.value, v, v - r.score.value);
      ++higher;
    }
  }
  for (const RecordedScore& r : now)
    if (recorded.find({r.case_name, r.score.channel}) == recorded.end()) {
      std::fprintf(out, "  not recorded: %s %s = %.4f: record it\n", r.case_name.c_str(),
                   r.score.channel.c_str(), r.score.value);
      ++fresh;
    }
  const bool ok = lower == 0 && missing == 0 && bad == 0;
  std::fprintf(out,
               "check %s: %d scores compared, %d lower by more than %.2f, %d missing, %d not a "
               "number, %d higher, %d not recorded",
               ok ? "passed" : "FAILED", compared, lower, kTolerance, missing, bad, higher, fresh);
  if (skipped > 0) std::fprintf(out, " (%d recorded scores of cases not run)", skipped);
  std::fprintf(out, "\n");
  return ok;
}

std::string readme_block(const std::vector<RecordedScore>& record, const std::string& record_name,
                         const std::string& readme_name) {
  // A case with more than kRowsPerCase scores (the spine components: one per level and
  // direction) is one summary row: its count, how many score 1, the lowest, the mean.
  constexpr size_t kRowsPerCase = 8;
  std::ostringstream s;
  int goals = 0, met = 0;
  s << "\n| case | channel | what | model | goal | met |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < record.size();) {
    size_t j = i;
    while (j < record.size() && record[j].case_name == record[i].case_name) ++j;
    for (size_t k = i; k < j; ++k) {
      const bool has_goal = record[k].score.goal >= 0.0;
      goals += has_goal ? 1 : 0;
      met += has_goal && record[k].score.value >= record[k].score.goal ? 1 : 0;
    }
    if (j - i > kRowsPerCase) {
      size_t low = i, ones = 0, case_goals = 0, case_met = 0;
      double sum = 0.0;
      bool same_what = true;
      for (size_t k = i; k < j; ++k) {
        const Score& x = record[k].score;
        if (x.value < record[low].score.value) low = k;
        ones += x.value >= 1.0 ? 1 : 0;
        sum += x.value;
        same_what = same_what && x.what == record[i].score.what;
        case_goals += x.goal >= 0.0 ? 1 : 0;
        case_met += x.goal >= 0.0 && x.value >= x.goal ? 1 : 0;
      }
      s << "| " << cell(record[i].case_name) << " | " << (j - i) << " channels, " << ones
        << " at 1.000; the lowest " << cell(record[low].score.channel) << " | "
        << (same_what ? cell(record[i].score.what) : std::string("several")) << " | mean "
        << fmt("%.3f", sum / static_cast<double>(j - i)) << ", lowest "
        << fmt("%.3f", record[low].score.value) << " | "
        << (case_goals > 0 ? std::to_string(case_goals) + " goals" : std::string("-")) << " | "
        << (case_goals > 0 ? std::to_string(case_met) + " met" : std::string("-")) << " |\n";
    } else {
      for (size_t k = i; k < j; ++k) {
        const RecordedScore& r = record[k];
        const bool has_goal = r.score.goal >= 0.0;
        const bool ok = has_goal && r.score.value >= r.score.goal;
        s << "| " << cell(r.case_name) << " | " << cell(r.score.channel) << " | "
          << cell(r.score.what) << " | " << fmt("%.3f", r.score.value) << " | "
          << (has_goal ? fmt("%.3f", r.score.goal) : std::string("-")) << " | "
          << (has_goal ? (ok ? "yes" : "no") : "-") << " |\n";
      }
    }
    i = j;
  }
  s << "\n"
    << record.size() << " scores, " << met << " of " << goals << " goals met (every score in `"
    << record_name << "` and `validation/report/report.md`). "
    << "Written by `hbm validate --readme " << readme_name << "` from `" << record_name
    << "` (not by hand; `hbm validate --readme-check` compares).\n\n";
  return s.str();
}

std::string read_readme_block(const std::filesystem::path& file) {
  const std::string text = read_text(file);
  const auto [b, e] = block_range(text, file);
  return text.substr(b, e - b);
}

void write_readme_block(const std::filesystem::path& file, const std::string& block) {
  std::string text = read_text(file);
  const auto [b, e] = block_range(text, file);
  text.replace(b, e - b, block);
  write_text(file, text);
}

}  // namespace hbm::cli::validation
