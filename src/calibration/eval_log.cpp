#include "calibration/eval_log.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/output_dir.hpp"

namespace grainlab::calibration {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* schema = "grainlab.calibration-log/1";

std::string utc_now() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

json to_json(const Evaluation& e, const std::vector<std::string>& names) {
  json params = json::object();
  for (std::size_t k = 0; k < names.size(); ++k) params[names[k]] = e.x[k];
  json terms = json::object();
  for (const auto& [k, v] : e.terms)
    if (std::isfinite(v)) terms[k] = v;  // a term that does not apply is left out (never null)
  json j = {{"index", e.index}, {"params", params}, {"ok", e.ok}, {"terms", terms},
            {"wall_time_s", e.wall_time_s}, {"folder", e.folder}, {"utc", e.utc}};
  if (e.ok) j["total"] = e.total;
  else j["error"] = e.error;
  return j;
}

Expected<Evaluation> from_json(const json& j, const std::vector<std::string>& names, const std::string& where) {
  try {
    Evaluation e;
    e.index = j.at("index").get<std::size_t>();
    const json& p = j.at("params");
    for (const auto& n : names) {
      if (!p.contains(n)) return make_error("{}: params has no '{}'", where, n);
      e.x.push_back(p.at(n).get<double>());
    }
    e.ok = j.at("ok").get<bool>();
    if (e.ok) e.total = j.at("total").get<double>();
    else e.error = j.value("error", "");
    const json terms = j.value("terms", json::object());  // a named copy: items() must not outlive it
    for (const auto& [k, v] : terms.items()) e.terms[k] = v.get<double>();
    e.wall_time_s = j.value("wall_time_s", 0.0);
    e.folder = j.value("folder", "");
    e.utc = j.value("utc", "");
    return e;
  } catch (const std::exception& ex) {
    return make_error("{}: {}", where, ex.what());
  }
}

}  // namespace

std::vector<std::uint64_t> bits_key(std::span<const double> x) {
  std::vector<std::uint64_t> k(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) k[i] = std::bit_cast<std::uint64_t>(x[i] == 0.0 ? 0.0 : x[i]);
  return k;
}

Expected<EvaluationLog> EvaluationLog::open(const fs::path& path, std::vector<std::string> names,
                                            std::string fingerprint) {
  EvaluationLog log;
  log.path_ = path;
  log.names_ = std::move(names);
  log.fingerprint_ = std::move(fingerprint);
  const json header = {{"schema", schema}, {"parameters", log.names_}, {"objective", log.fingerprint_}};
  if (!fs::exists(path)) {
    std::ofstream o(path, std::ios::app);
    if (!o) return make_error("cannot create '{}'", path.string());
    o << header.dump() << '\n';
    o.flush();
    if (!o) return make_error("cannot write '{}'", path.string());
    return log;
  }
  std::ifstream in(path);
  if (!in) return make_error("cannot read '{}'", path.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const bool torn_end = [&] {  // the file does not end with a newline: the last line is torn
    std::ifstream b(path, std::ios::binary | std::ios::ate);
    const auto size = static_cast<std::streamoff>(b.tellg());
    if (size <= 0) return false;
    b.seekg(size - 1);
    char c = 0;
    b.get(c);
    return c != '\n';
  }();
  if (lines.empty()) return make_error("{}: empty log (expected a header line)", path.string());
  json h;
  try {
    h = json::parse(lines[0]);
  } catch (const std::exception& e) {
    return make_error("{}:1: not a calibration log header: {}", path.string(), e.what());
  }
  if (h.value("schema", "") != schema)
    return make_error("{}:1: expected schema \"{}\", got {}", path.string(), schema, h.value("schema", json()).dump());
  const auto logged_names = h.value("parameters", std::vector<std::string>{});
  if (logged_names != log.names_)
    return make_error("{}:1: the log fits parameters {} but the configuration fits {}: use another -o DIR",
                      path.string(), json(logged_names).dump(), json(log.names_).dump());
  if (h.value("objective", "") != log.fingerprint_)
    return make_error("{}:1: the log was written for another objective (lab data, specimens, numerics, strain grid "
                      "or weights differ: fingerprint {} here, {} in the log): use another -o DIR",
                      path.string(), log.fingerprint_, h.value("objective", ""));
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const std::string where = fmt::format("{}:{}", path.string(), k + 1);
    if (lines[k].find_first_not_of(" \t\r") == std::string::npos) continue;
    json j;
    try {
      j = json::parse(lines[k]);
    } catch (const std::exception& e) {
      if (k + 1 == lines.size() && torn_end) {  // written when the run was stopped: drop it
        log.warnings_.push_back(fmt::format("{}: torn last line ignored (an interrupted write)", where));
        break;
      }
      return make_error("{}: not a JSON evaluation record: {}", where, e.what());
    }
    auto e = from_json(j, log.names_, where);
    if (!e) return e.error();
    e->index = log.entries_.size();
    if (e->ok) log.by_bits_.emplace(bits_key(e->x), log.entries_.size());
    log.entries_.push_back(std::move(*e));
  }
  if (torn_end && !log.warnings_.empty()) {
    // Drop the torn bytes so that the next record starts on a line of its own.
    std::string kept;
    for (std::size_t k = 0; k + 1 < lines.size(); ++k) kept += lines[k] + '\n';
    if (auto r = write_text_file_atomic(path, kept); !r) return r.error();
  } else if (torn_end) {
    std::ofstream o(path, std::ios::app);
    o << '\n';
  }
  return log;
}

const Evaluation* EvaluationLog::find(std::span<const double> x) const {
  auto it = by_bits_.find(bits_key(x));
  return it == by_bits_.end() ? nullptr : &entries_[it->second];
}

Expected<void> EvaluationLog::append(Evaluation e) {
  e.index = entries_.size();
  if (e.x.size() != names_.size()) return make_error("evaluation has {} values for {} parameters", e.x.size(), names_.size());
  if (e.ok && !std::isfinite(e.total)) {
    e.ok = false;
    e.error = "non-finite misfit";
  }
  std::ofstream o(path_, std::ios::app);
  if (!o) return make_error("cannot append to '{}'", path_.string());
  o << to_json(e, names_).dump() << '\n';
  o.flush();
  if (!o) return make_error("cannot append to '{}'", path_.string());
  if (e.ok) by_bits_.emplace(bits_key(e.x), entries_.size());
  entries_.push_back(std::move(e));
  return {};
}

Expected<Evaluation> CachedObjective::operator()(std::span<const double> x) {
  if (const Evaluation* e = log_.find(x)) {
    ++replayed_;
    Evaluation r = *e;
    r.replayed = true;
    sequence_.push_back(r);
    return r;
  }
  ++calls_;
  const auto t0 = std::chrono::steady_clock::now();
  auto v = fn_(x);
  Evaluation e;
  e.x.assign(x.begin(), x.end());
  e.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.utc = utc_now();
  if (v) {
    e.total = v->total;
    e.terms = v->terms;
    e.folder = v->folder;
    if (!std::isfinite(e.total)) {
      e.ok = false;
      e.error = "non-finite misfit";
    }
  } else {
    e.ok = false;
    e.error = v.error().message;
  }
  if (auto r = log_.append(e); !r) return r.error();
  e = log_.entries().back();
  if (!e.ok) return make_error("evaluation {} failed: {}", e.index, e.error);
  sequence_.push_back(e);
  return e;
}

}  // namespace grainlab::calibration
