// grainlab report RUN_OR_STUDY_DIR: figures (SVG) and one self-contained report.html.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "report/report.hpp"

namespace grainlab::cli {

void add_report_command(CLI::App& app) {
  auto opt = std::make_shared<report::ReportOptions>();
  auto json_out = std::make_shared<bool>(false);
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("report", "Figures (SVG) and a self-contained report.html of a run or a study");
  sub->add_option("RUN_OR_STUDY_DIR", *input, "a run folder (history.csv + summary.json) or a folder of runs")->required();
  sub->add_option("-o,--output", *out, "where to write (default: RUN_OR_STUDY_DIR/report, never overwritten)");
  sub->add_option("--window", opt->analysis.smoothing_window, "smoothing window in axial strain [-]")->capture_default_str();
  sub->add_flag("--png", opt->png, "also write each figure as PNG (needs rsvg-convert, Debian librsvg2-bin)");
  sub->add_flag("--json", *json_out, "print what was written as one JSON document");
  register_command(app, sub, [=] {
    opt->input = *input;
    opt->out_dir = *out;
    auto r = report::write_report(*opt);
    if (!r) {
      fmt::print(stderr, "grainlab report: {}\n", r.error().message);
      return static_cast<int>(exit_bad_input);
    }
    for (const auto& w : r->warnings) fmt::print(stderr, "warning: {}\n", w);
    for (const auto& s : r->skipped) fmt::print(stderr, "not drawn: {}\n", s);
    if (*json_out) {
      nlohmann::json j = {{"dir", r->dir.string()}, {"report", (r->dir / "report.html").string()},
                          {"figures", r->figures}, {"runs", r->runs}, {"skipped", r->skipped}};
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("wrote {} ({} figures, {} tests)\n", (r->dir / "report.html").string(), r->figures.size(), r->runs.size());
    }
    return static_cast<int>(exit_ok);
  });
}

}  // namespace grainlab::cli
