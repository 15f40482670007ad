#include "core/study/reproduce_page.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "core/io/figures.h"
#include "core/io/report.h"

namespace aquapath::core {

namespace {

using json = nlohmann::json;

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

int decimals_of(const std::string& metric) {
  if (metric.rfind("posterior", 0) == 0 || metric.rfind("objective", 0) == 0) return 4;
  if (metric == "iterations" || metric == "bytes_sent" || metric == "frames_sent" || metric == "converged") return 0;
  return 2;
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string refs(const Experiment& e) {
  std::string out = (e.extension ? "this project's extension, not a thesis claim; cf. §" : "§") + e.section;
  for (const std::string& t : e.tables) out += ", Table " + t;
  for (const std::string& f : e.figures) out += ", Fig. " + f;
  return out;
}

std::string verdict_class(const std::string& v) {
  if (v == kReproduced || v == kHolds) return "ok";
  if (v == kTrend || v == kHoldsInPart) return "trend";
  if (v == kDiffers || v == kDoesNotHold) return "differs";
  return "shown";
}

std::string esc(const std::string& s) { return xml_escape(s); }

/// The rows × columns table as cells of text: label, then thesis / ours / difference per column.
std::vector<std::vector<std::string>> table_cells(const ExperimentResult& r) {
  const Experiment& e = *r.experiment;
  std::vector<std::vector<std::string>> out;
  for (const RowResult& row : r.rows) {
    std::vector<std::string> cells{row.label};
    for (size_t c = 0; c < e.columns.size(); ++c) {
      const CellResult& cell = row.cells[c];
      const int d = decimals_of(e.columns[c].metric);
      cells.push_back(cell.thesis ? fmt(*cell.thesis, d) : "");
      cells.push_back(fmt(cell.ours, d));
      cells.push_back(cell.thesis ? fmt(cell.ours - *cell.thesis, d) : "");
    }
    cells.push_back(row.verdict);
    out.push_back(cells);
  }
  return out;
}

std::string tolerance_text(const ExperimentColumn& c) {
  return c.tolerance ? "±" + fmt(*c.tolerance, decimals_of(c.metric)) : "not judged";
}

}  // namespace

json reproduce_json(const ReproduceRun& run) {
  json experiments = json::array();
  int figures = 0;
  for (const ExperimentResult& r : run.results) {
    const Experiment& e = *r.experiment;
    json columns = json::array();
    for (const ExperimentColumn& c : e.columns) {
      columns.push_back({{"name", c.name},
                         {"metric", c.metric},
                         {"run", c.run},
                         {"tolerance", c.tolerance ? json(*c.tolerance) : json(nullptr)},
                         {"why", c.why}});
    }
    json rows = json::array();
    for (size_t i = 0; i < r.rows.size(); ++i) {
      json cells = json::array();
      for (const CellResult& cell : r.rows[i].cells) {
        cells.push_back({{"thesis", cell.thesis ? json(*cell.thesis) : json(nullptr)},
                         {"ours", number_or_null(cell.ours)},
                         {"difference", cell.thesis ? number_or_null(cell.ours - *cell.thesis) : json(nullptr)},
                         {"verdict", cell.verdict}});
      }
      json set = json::object();
      for (const KeyOverride& o : e.rows[i].set) set[o.path] = o.value;
      rows.push_back({{"label", r.rows[i].label},
                      {"set", set},
                      {"algorithm", e.rows[i].algorithm},
                      {"prelude", e.rows[i].prelude_depth ? "depth" : ""},
                      {"cells", cells},
                      {"verdict", r.rows[i].verdict}});
    }
    auto checks = [](const std::vector<CheckResult>& list) {
      json out = json::array();
      for (const CheckResult& c : list) {
        out.push_back({{"text", c.text}, {"verdict", c.verdict}, {"evidence", c.evidence}, {"table", c.table}});
      }
      return out;
    };
    json names = json::array();
    for (const PageFigure& f : r.figures) names.push_back(f.name);
    figures += static_cast<int>(r.figures.size());
    json item = {{"id", e.id},
                 {"title", e.title},
                 {"thesis", {{"section", e.section}, {"tables", e.tables}, {"figures", e.figures}}},
                 {"extension", e.extension},
                 {"mode", e.network ? "network" : "reference"},
                 {"thesis_setup", e.setup},
                 {"our_setup", e.ours},
                 {"reason", e.reason},
                 {"scenario", e.scenario_path},
                 {"columns", columns},
                 {"rows", rows},
                 {"trends", checks(r.trends)},
                 {"claims", checks(r.claims)},
                 {"verdict", r.verdict},
                 {"summary", r.summary},
                 {"figures", names},
                 {"seconds", r.seconds}};
    if (r.sweep) item["sweep"] = sweep_json(*r.sweep);
    experiments.push_back(item);
  }
  json not_set_up = json::array();
  for (const NotSetUp& n : run.not_set_up) not_set_up.push_back({{"what", n.what}, {"why", n.why}});
  return {{"command", run.command},
          {"jobs", run.jobs},
          {"seconds", run.seconds},
          {"figures", figures},
          {"experiments", experiments},
          {"not_set_up", not_set_up},
          {"thesis_values", "transcribed from S. Banerjee (2014), chapter 5; every other number is from this run"}};
}

std::string reproduce_markdown(const ReproduceRun& run) {
  std::ostringstream out;
  out << "# Chapter 5, reproduced\n\n"
      << "S. Banerjee, *A comparative study of underwater robot path planning algorithms for adaptive sampling in a "
         "network of sensors*, 2014, chapter 5. Thesis values are transcribed (marked *thesis*); every other number "
         "comes from this run: `"
      << run.command << "` (" << fmt(run.seconds, 1) << " s, " << run.jobs << " jobs).\n\n"
      << "| experiment | thesis | verdict | summary |\n|---|---|---|---|\n";
  for (const ExperimentResult& r : run.results) {
    out << "| [" << r.experiment->id << "](#" << r.experiment->id << ") " << r.experiment->title << " | "
        << refs(*r.experiment) << " | " << r.verdict << " | " << r.summary << " |\n";
  }
  for (const ExperimentResult& r : run.results) {
    const Experiment& e = *r.experiment;
    out << "\n## " << e.id << ": " << e.title << "\n\n"
        << "*" << refs(e) << "* — verdict: **" << r.verdict << "** (" << r.summary << ")\n\n"
        << (e.extension ? "**The question (this project's, not the thesis'):** " : "**The thesis:** ") << e.setup
        << "\n\n";
    if (!e.ours.empty()) out << "**Here:** " << e.ours << " Scenario: `" << e.scenario_path << "`.\n\n";
    if (!e.reason.empty()) out << "**Where it differs, and why:** " << e.reason << "\n\n";
    if (!r.rows.empty() && !e.columns.empty()) {
      out << "| row |";
      for (const ExperimentColumn& c : e.columns) {
        out << " " << c.name << " (thesis) | ours | diff (" << tolerance_text(c) << ") |";
      }
      out << " verdict |\n|---|";
      for (size_t c = 0; c < e.columns.size(); ++c) out << "---:|---:|---:|";
      out << "---|\n";
      for (const auto& cells : table_cells(r)) {
        out << "|";
        for (const std::string& c : cells) out << " " << c << " |";
        out << "\n";
      }
      out << "\n";
    }
    for (const auto* list : {&r.trends, &r.claims}) {
      for (const CheckResult& c : *list) {
        out << "- *" << c.text << "* — **" << c.verdict << "**: " << c.evidence << "\n";
        if (!c.table.empty()) {
          out << "\n";
          for (size_t i = 0; i < c.table.size(); ++i) {
            out << "|";
            for (const std::string& cell : c.table[i]) out << " " << cell << " |";
            out << "\n";
            if (i == 0) {
              out << "|";
              for (size_t k = 0; k < c.table[i].size(); ++k) out << "---|";
              out << "\n";
            }
          }
          out << "\n";
        }
      }
    }
    for (const PageFigure& f : r.figures) out << "![" << f.caption << "](figures/" << f.name << ")\n";
  }
  if (!run.not_set_up.empty()) {
    out << "\n## Not set up\n\n| what | why |\n|---|---|\n";
    for (const NotSetUp& n : run.not_set_up) out << "| " << n.what << " | " << n.why << " |\n";
  }
  return out.str();
}

std::string reproduce_html(const ReproduceRun& run) {
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      << "<title>aquapath: thesis chapter 5, reproduced</title>\n<style>\n"
      << "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
      << "table{border-collapse:collapse;margin:.8em 0;font-size:.9em}td,th{border:1px solid #ccc;padding:3px 7px}"
      << "th{background:#f2f2f2}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
      << ".verdict{display:inline-block;padding:1px 8px;border-radius:9px;font-weight:bold;font-size:.9em}\n"
      << ".ok{background:#cdeccd}.trend{background:#fbeaa7}.differs{background:#f6c6c6}.shown{background:#e4e4e4}\n"
      << "td.thesis{color:#555;font-style:italic}figure.fig{display:inline-block;margin:.5em;vertical-align:top}"
      << "figure.fig svg{max-width:100%;height:auto}figcaption{font-size:.85em;max-width:800px}\n"
      << "section.experiment{border-top:2px solid #888;margin-top:2em}\n</style>\n</head>\n<body>\n"
      << "<h1>Thesis chapter 5, reproduced</h1>\n<p>S. Banerjee, <i>A comparative study of underwater robot path "
         "planning algorithms for adaptive sampling in a network of sensors</i>, 2014, chapter 5. Values marked "
         "<i>thesis</i> are transcribed from it; every other number on this page was computed by this run: <code>"
      << esc(run.command) << "</code> (" << fmt(run.seconds, 1) << " s with " << run.jobs << " jobs).</p>\n"
      << "<table class=\"summary\"><tr><th>experiment</th><th>thesis</th><th>verdict</th><th>summary</th></tr>\n";
  for (const ExperimentResult& r : run.results) {
    out << "<tr><td><a href=\"#" << esc(r.experiment->id) << "\">" << esc(r.experiment->id) << "</a> "
        << esc(r.experiment->title) << "</td><td>" << esc(refs(*r.experiment)) << "</td><td><span class=\"verdict "
        << verdict_class(r.verdict) << "\">" << esc(r.verdict) << "</span></td><td>" << esc(r.summary)
        << "</td></tr>\n";
  }
  out << "</table>\n";
  for (const ExperimentResult& r : run.results) {
    const Experiment& e = *r.experiment;
    out << "<section class=\"experiment\" id=\"" << esc(e.id) << "\" data-verdict=\"" << esc(r.verdict)
        << "\" data-figures=\"" << r.figures.size() << "\">\n<h2>" << esc(e.id) << ": " << esc(e.title)
        << "</h2>\n<p><b>" << esc(refs(e)) << "</b> — <span class=\"verdict " << verdict_class(r.verdict) << "\">"
        << esc(r.verdict) << "</span> " << esc(r.summary) << "</p>\n<p><b>"
        << (e.extension ? "The question (this project's, not the thesis'):" : "The thesis:") << "</b> " << esc(e.setup)
        << "</p>\n";
    if (!e.ours.empty()) {
      out << "<p><b>Here:</b> " << esc(e.ours) << " Scenario: <code>" << esc(e.scenario_path) << "</code>.</p>\n";
    }
    if (!e.reason.empty()) out << "<p><b>Where it differs, and why:</b> " << esc(e.reason) << "</p>\n";
    if (!r.rows.empty() && !e.columns.empty()) {
      out << "<table class=\"rows\"><tr><th rowspan=\"2\">row</th>";
      for (const ExperimentColumn& c : e.columns) {
        out << "<th colspan=\"3\">" << esc(c.name) << " <small>(" << esc(c.metric) << ", " << esc(tolerance_text(c))
            << ")</small></th>";
      }
      out << "<th rowspan=\"2\">verdict</th></tr>\n<tr>";
      for (size_t c = 0; c < e.columns.size(); ++c) out << "<th>thesis</th><th>ours</th><th>diff</th>";
      out << "</tr>\n";
      const auto cells = table_cells(r);
      for (size_t i = 0; i < cells.size(); ++i) {
        out << "<tr><td>" << esc(cells[i][0]) << "</td>";
        for (size_t c = 0; c < e.columns.size(); ++c) {
          const CellResult& cell = r.rows[i].cells[c];
          out << "<td class=\"n thesis\">" << esc(cells[i][1 + 3 * c]) << "</td><td class=\"n "
              << verdict_class(cell.verdict) << "\">" << esc(cells[i][2 + 3 * c]) << "</td><td class=\"n\">"
              << esc(cells[i][3 + 3 * c]) << "</td>";
        }
        out << "<td><span class=\"verdict " << verdict_class(r.rows[i].verdict) << "\">" << esc(r.rows[i].verdict)
            << "</span></td></tr>\n";
      }
      out << "</table>\n";
      for (const ExperimentColumn& c : e.columns) {
        if (!c.why.empty()) out << "<p><small><b>" << esc(c.name) << ":</b> " << esc(c.why) << "</small></p>\n";
      }
    }
    for (const auto* list : {&r.trends, &r.claims}) {
      for (const CheckResult& c : *list) {
        out << "<div class=\"check\"><p><i>" << esc(c.text) << "</i> — <span class=\"verdict "
            << verdict_class(c.verdict) << "\">" << esc(c.verdict) << "</span> " << esc(c.evidence) << "</p>\n";
        if (!c.table.empty()) {
          out << "<table>";
          for (size_t i = 0; i < c.table.size(); ++i) {
            out << "<tr>";
            for (const std::string& cell : c.table[i])
              out << (i ? "<td>" : "<th>") << esc(cell) << (i ? "</td>" : "</th>");
            out << "</tr>\n";
          }
          out << "</table>\n";
        }
        out << "</div>\n";
      }
    }
    for (const PageFigure& f : r.figures) {
      out << "<figure class=\"fig\" data-name=\"" << esc(f.name) << "\">\n"
          << f.svg << "<figcaption>" << esc(f.caption) << "</figcaption></figure>\n";
    }
    out << "</section>\n";
  }
  if (!run.not_set_up.empty()) {
    out << "<section class=\"not-set-up\"><h2>Not set up</h2><table><tr><th>what</th><th>why</th></tr>\n";
    for (const NotSetUp& n : run.not_set_up) {
      out << "<tr><td>" << esc(n.what) << "</td><td>" << esc(n.why) << "</td></tr>\n";
    }
    out << "</table></section>\n";
  }
  out << "</body>\n</html>\n";
  return out.str();
}

void write_reproduce(const ReproduceRun& run, const std::string& out_dir) {
  const std::string json_text = reproduce_json(run).dump(1) + "\n";
  const std::string md = reproduce_markdown(run);
  const std::string html = reproduce_html(run);
  const std::filesystem::path dir(out_dir);
  std::filesystem::create_directories(dir / "figures");
  for (const ExperimentResult& r : run.results) {
    for (const PageFigure& f : r.figures) write_file_atomically((dir / "figures" / f.name).string(), f.svg);
  }
  write_file_atomically((dir / "reproduce.json").string(), json_text);
  write_file_atomically((dir / "report.md").string(), md);
  write_file_atomically((dir / "index.html").string(), html);
}

}  // namespace aquapath::core
