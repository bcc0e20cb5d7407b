#pragma once
// Helpers for the calibration tests: temporary folders, synthetic history.csv files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "support/scratch.hpp"
#include "triaxial/protocol.hpp"

namespace grainlab::calibration::testing {

/// A fresh folder `name` in the process's scratch folder (removed at exit).
inline std::filesystem::path temp_dir(const std::string& name) {
  const auto d = grainlab::test::scratch_dir("calibration", name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// A history.csv with rows every `step` up to `eps_end`: q(ε), ε_v(ε), p'(ε) given (SI).
inline std::string synthetic_history(double eps_end, double step, const std::function<double(double)>& q,
                                     const std::function<double(double)>& eps_v,
                                     const std::function<double(double)>& p) {
  std::vector<triaxial::HistoryRow> rows;
  const int n = static_cast<int>(std::lround(eps_end / step));
  for (int k = 0; k <= n; ++k) {
    triaxial::HistoryRow r;
    r.eps_a = k * step;
    r.eps_v = eps_v(r.eps_a);
    r.eps_d = r.eps_a - r.eps_v / 3;
    r.q = q(r.eps_a);
    r.p = p(r.eps_a);
    r.sigma3 = r.p - r.q / 3;
    r.sigma2 = r.sigma3;
    r.sigma1 = r.sigma3 + r.q;
    r.du = 400e3 - r.sigma3;
    r.e = 0.7;
    r.q_lw = r.q;
    r.p_lw = r.p;
    rows.push_back(r);
  }
  return triaxial::history_csv(rows);
}

}  // namespace grainlab::calibration::testing
